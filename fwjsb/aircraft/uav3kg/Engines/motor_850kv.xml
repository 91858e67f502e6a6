<?xml version="1.0"?>
<!-- A generic 850 Kv outrunner on a 3S (12.6 V full) pack, the usual motor class for a
     3 kg, 2 m electric trainer. Values are round numbers typical of such motors' data
     sheets (Kv 800-900 rpm/V, winding resistance 0.05-0.08 ohm, no-load current 0.6-1 A);
     see docs/aircraft.md. -->
<brushless_dc_motor name="motor_850kv">
  <velocityconstant> 850 </velocityconstant>   <!-- rpm per volt -->
  <coilresistance> 0.06 </coilresistance>      <!-- ohm -->
  <noloadcurrent> 0.8 </noloadcurrent>         <!-- A -->
  <maxvolts> 12.6 </maxvolts>                  <!-- V at throttle 1 -->
  <deceleration_factor> 0.1 </deceleration_factor>
</brushless_dc_motor>
