<?xml version="1.0"?>
<!-- A 12x6 in fixed-pitch two-blade propeller. C_THRUST and C_POWER are smooth curves with
     the shape and magnitude of published wind-tunnel data for 10-12 in small-UAV propellers
     (static C_T ~0.10, C_P ~0.048, zero thrust near J = 0.7, peak efficiency ~0.63 near
     J = 0.5); see docs/aircraft.md. The table below is our own, not any vendor's file. -->
<propeller name="prop_12x6">
  <!-- Two rotor inertias. <ixx> is what JSBSim reads: 1.0e-3 kg m^2, the lightest rotor its trim converges on
       (FGPropulsion's engine steady-state search marches in explicit 0.5 s steps and diverges on a lighter one), so
       that plain JSBSim and FlightGear trim this airplane from 9 to 20 m/s. <physical_ixx> is the physical rotor,
       blade (25 g, (1/12) m D^2 = 1.9e-4) plus motor bell (~6e-5): JSBSim ignores the element; fwjsb trims with
       <ixx> and flies <physical_ixx> (fwjsb/airframe/variants.py, docs/aircraft.md). A steady state does not
       depend on the rotor's inertia; only the thrust's lag behind the throttle does (0.075 s against 0.3 s). -->
  <ixx unit="KG*M2"> 1.0e-3 </ixx>
  <physical_ixx unit="KG*M2"> 2.5e-4 </physical_ixx>
  <diameter unit="IN"> 12 </diameter>
  <numblades> 2 </numblades>
  <constspeed> 0 </constspeed>
  <table name="C_THRUST" type="internal">
    <tableData>
      0.00  0.1050
      0.05  0.1040
      0.10  0.1020
      0.15  0.0990
      0.20  0.0950
      0.25  0.0900
      0.30  0.0840
      0.35  0.0770
      0.40  0.0690
      0.45  0.0600
      0.50  0.0500
      0.55  0.0390
      0.60  0.0270
      0.65  0.0140
      0.70  0.0000
      0.75 -0.0140
      0.80 -0.0290
      1.00 -0.0900
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
      0.00  0.0480
      0.05  0.0485
      0.10  0.0490
      0.15  0.0490
      0.20  0.0488
      0.25  0.0483
      0.30  0.0475
      0.35  0.0463
      0.40  0.0447
      0.45  0.0427
      0.50  0.0400
      0.55  0.0367
      0.60  0.0327
      0.65  0.0280
      0.70  0.0225
      0.75  0.0160
      0.80  0.0090
      1.00 -0.0250
    </tableData>
  </table>
</propeller>
