<?xml version="1.0"?>
<!--
  uav3kg: a 3 kg electric fixed-wing UAV for the fwjsb testbed.

  Mass is the paper's (Flores et al., Sec. IV: m = 3 kg); the inertias come from a component build-up
  (docs/aircraft.md), the paper's I_y = 1 kg m^2 being a named variant (fwjsb/variants.py).
  Geometry, aerodynamics and propulsion are chosen from published small-UAV data so that the
  best lift-to-drag angle of attack (6 deg, as the paper states) is the cruise point and the
  paper's V_d formula holds; every number and its source is in docs/aircraft.md.

  Conventions (structural frame): x aft from the nose, y right, z up, metres.
  Control-surface signs: elevator positive = trailing edge down = nose down (Cm_de < 0);
  aileron positive = roll right (Cl_da > 0); rudder positive = trailing edge left = nose left
  (Cn_dr < 0).
-->
<fdm_config name="uav3kg" version="2.0" release="ALPHA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>fwjsb</author>
    <description>3 kg electric fixed-wing UAV (Flores et al. full-controller testbed)</description>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 0.60 </wingarea>
    <wingspan unit="M"> 2.00 </wingspan>
    <chord unit="M"> 0.30 </chord>
    <htailarea unit="M2"> 0.09 </htailarea>
    <htailarm unit="M"> 0.85 </htailarm>
    <vtailarea unit="M2"> 0.05 </vtailarea>
    <vtailarm unit="M"> 0.85 </vtailarm>
    <location name="AERORP" unit="M"> <x> 0.30 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0.10 </x> <y> 0 </y> <z> 0.05 </z> </location>
    <location name="VRP" unit="M"> <x> 0.30 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <!-- From the component build-up of docs/aircraft.md (the tool fwjsb.tools.inertia with its write option sets
         these four numbers). The paper's I_y = 1 kg m^2 is the run-time variant paper_inertia. -->
    <ixx unit="KG*M2"> 0.3253 </ixx>
    <iyy unit="KG*M2"> 0.2216 </iyy>
    <izz unit="KG*M2"> 0.5345 </izz>
    <ixy unit="KG*M2"> 0 </ixy>
    <ixz unit="KG*M2"> 0.0138 </ixz>
    <iyz unit="KG*M2"> 0 </iyz>
    <emptywt unit="KG"> 3.0 </emptywt>
    <location name="CG" unit="M"> <x> 0.30 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <!-- No JSBSim contacts: fwjsb ends a flight at its first ground contact (the fault ground_contact), so the
       ground's reaction never acts on a flight it records, and JSBSim would evaluate six contacts at every step
       (~20 % of a run(), issue 27). The airplane's lowest points, its tricycle gear (wire legs and wheels),
       wing tips and tail, are in <fwjsb_hull> below, which JSBSim ignores: fwjsb checks every one of them
       against the ground at every guidance step (fwjsb/plants/jsbsim/plant.py ground_contact). To roll the airplane
       on the ground in plain JSBSim, give it BOGEY contacts here (docs/aircraft.md). -->
  <ground_reactions/>

  <fwjsb_hull>
    <!-- The points where the airframe meets the ground first (structural frame: x aft, y right, z up). -->
    <point name="NOSE"> <location unit="M"> <x> 0.05 </x> <y> 0 </y> <z> -0.15 </z> </location> </point>
    <point name="LEFT_MAIN"> <location unit="M"> <x> 0.36 </x> <y> -0.15 </y> <z> -0.15 </z> </location> </point>
    <point name="RIGHT_MAIN"> <location unit="M"> <x> 0.36 </x> <y> 0.15 </y> <z> -0.15 </z> </location> </point>
    <point name="LEFT_WING_TIP"> <location unit="M"> <x> 0.35 </x> <y> -1.0 </y> <z> 0.0 </z> </location> </point>
    <point name="RIGHT_WING_TIP"> <location unit="M"> <x> 0.35 </x> <y> 1.0 </y> <z> 0.0 </z> </location> </point>
    <point name="TAIL"> <location unit="M"> <x> 1.20 </x> <y> 0 </y> <z> -0.05 </z> </location> </point>
  </fwjsb_hull>

  <propulsion>
    <engine file="motor_850kv">
      <feed>0</feed>
      <thruster file="prop_12x6">
        <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0 </p_factor>
      </thruster>
    </engine>
    <!-- A battery modelled as a massless tank so that JSBSim's propulsion bookkeeping is complete. -->
    <tank type="FUEL">
      <location unit="M"> <x> 0.30 </x> <y> 0 </y> <z> 0 </z> </location>
      <capacity unit="LBS"> 0.0001 </capacity>
      <contents unit="LBS"> 0.0001 </contents>
    </tank>
  </propulsion>

  <system name="fwjsb inner loops">
    <!-- The inner loops of fwjsb/inner/ as JSBSim components, for speed (the Python loops are the reference:
         tests/test_inner_loops_fcs.py flies both and asserts identical series). Off unless fwjsb/ap/enabled = 1;
         fwjsb sets the gains below from its Python loop objects, the set-points at the guidance rate, and the
         integrator states and attitude samples at reset. Each integral is clamped and runs only inside its band,
         exactly as fwjsb.inner.pi.Integrator: the state property holds the previous step's value. Every
         expression keeps the Python loop's order of operations and units (qbar in Pa), so that the results are
         equal to the last bit. -->
    <property value="0"> fwjsb/ap/enabled </property>
    <property value="0"> fwjsb/ap/phi-cmd-rad </property>
    <property value="0"> fwjsb/ap/theta-cmd-rad </property>
    <property value="0"> fwjsb/ap/q-cmd-rad_sec </property>
    <property value="0"> fwjsb/ap/throttle-ff </property>
    <property value="0"> fwjsb/ap/thrust-cmd-n </property>
    <property value="0"> fwjsb/ap/throttle-min </property>
    <property value="1"> fwjsb/ap/throttle-max </property>
    <property value="1"> fwjsb/ap/qbar-ref-pa </property>
    <property value="0"> fwjsb/ap/aileron/k-phi </property>
    <property value="0"> fwjsb/ap/aileron/k-p </property>
    <property value="0"> fwjsb/ap/aileron/k-i </property>
    <property value="0"> fwjsb/ap/aileron/limit </property>
    <property value="0"> fwjsb/ap/aileron/band </property>
    <property value="0"> fwjsb/ap/aileron/integral-state </property>
    <property value="0"> fwjsb/ap/rudder/k-beta </property>
    <property value="0"> fwjsb/ap/rudder/k-r </property>
    <property value="0"> fwjsb/ap/rudder/k-p </property>
    <property value="0"> fwjsb/ap/rudder/k-i </property>
    <property value="0"> fwjsb/ap/rudder/limit </property>
    <property value="0"> fwjsb/ap/rudder/integral-state </property>
    <property value="0"> fwjsb/ap/elevator/k-theta </property>
    <property value="0"> fwjsb/ap/elevator/k-q </property>
    <property value="0"> fwjsb/ap/elevator/k-i </property>
    <property value="0"> fwjsb/ap/elevator/limit </property>
    <property value="0"> fwjsb/ap/elevator/integral-state </property>
    <property value="0"> fwjsb/ap/throttle/k-i </property>
    <property value="0"> fwjsb/ap/throttle/limit </property>
    <property value="0"> fwjsb/ap/throttle/integral-state </property>
    <property value="0"> fwjsb/ap/sampled/phi-rad </property>
    <property value="0"> fwjsb/ap/sampled/theta-rad </property>
    <property value="0"> fwjsb/ap/sampled/p-rad_sec </property>
    <property value="0"> fwjsb/ap/sampled/q-rad_sec </property>
    <property value="0"> fwjsb/ap/sampled/r-rad_sec </property>
    <!-- What the autopilot's estimate gets wrong (scenario sensors:, fwjsb/sensors.py), added to the samples the loops
         read; fwjsb sets them at the guidance rate. 0 without sensors (the samples are then the truth, bit for bit). -->
    <property value="0"> fwjsb/ap/sensor-error/phi-rad </property>
    <property value="0"> fwjsb/ap/sensor-error/theta-rad </property>
    <property value="0"> fwjsb/ap/sensor-error/p-rad_sec </property>
    <property value="0"> fwjsb/ap/sensor-error/q-rad_sec </property>
    <property value="0"> fwjsb/ap/sensor-error/r-rad_sec </property>
    <channel name="fwjsb inner loops" execute="fwjsb/ap/enabled">
      <fcs_function name="fwjsb/ap/schedule">
        <function><quotient><property> fwjsb/ap/qbar-ref-pa </property>
          <max><product><property> aero/qbar-psf </property><value> 47.880258980335843 </value></product>
               <product><value> 0.25 </value><property> fwjsb/ap/qbar-ref-pa </property></product></max>
        </quotient></function>
      </fcs_function>
      <!-- aileron from bank -->
      <fcs_function name="fwjsb/ap/aileron/error">
        <function><difference><property> fwjsb/ap/phi-cmd-rad </property><property> fwjsb/ap/sampled/phi-rad </property></difference></function>
      </fcs_function>
      <fcs_function name="fwjsb/ap/aileron/integral">
        <function><ifthen>
          <le><abs><property> fwjsb/ap/aileron/error </property></abs><property> fwjsb/ap/aileron/band </property></le>
          <max><product><value> -1 </value><property> fwjsb/ap/aileron/limit </property></product>
               <min><property> fwjsb/ap/aileron/limit </property>
                    <sum><property> fwjsb/ap/aileron/integral-state </property>
                         <product><property> fwjsb/ap/aileron/k-i </property><property> fwjsb/ap/aileron/error </property>
                                  <property> simulation/dt </property></product></sum></min></max>
          <property> fwjsb/ap/aileron/integral-state </property>
        </ifthen></function>
        <output> fwjsb/ap/aileron/integral-state </output>
      </fcs_function>
      <fcs_function name="fwjsb/ap/aileron/command">
        <function><product><property> fwjsb/ap/schedule </property><sum>
          <product><property> fwjsb/ap/aileron/k-phi </property><property> fwjsb/ap/aileron/error </property></product>
          <product><value> -1 </value><property> fwjsb/ap/aileron/k-p </property><property> fwjsb/ap/sampled/p-rad_sec </property></product>
          <property> fwjsb/ap/aileron/integral-state </property></sum></product></function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/aileron-cmd-norm </output>
      </fcs_function>
      <!-- rudder from sideslip (coordination, yaw damper about the turn rate, aileron-rudder interconnect) -->
      <fcs_function name="fwjsb/ap/rudder/turn-rate">
        <function><product>
          <quotient><value> 9.80665 </value>
                    <max><product><property> velocities/vt-fps </property><value> 0.3048 </value></product><value> 1 </value></max></quotient>
          <sin><property> fwjsb/ap/sampled/phi-rad </property></sin>
          <cos><property> fwjsb/ap/sampled/theta-rad </property></cos></product></function>
      </fcs_function>
      <fcs_function name="fwjsb/ap/rudder/integral">
        <function><max><product><value> -1 </value><property> fwjsb/ap/rudder/limit </property></product>
          <min><property> fwjsb/ap/rudder/limit </property>
               <sum><property> fwjsb/ap/rudder/integral-state </property>
                    <product><property> fwjsb/ap/rudder/k-i </property><property> aero/beta-rad </property>
                             <property> simulation/dt </property></product></sum></min></max></function>
        <output> fwjsb/ap/rudder/integral-state </output>
      </fcs_function>
      <fcs_function name="fwjsb/ap/rudder/command">
        <function><product><property> fwjsb/ap/schedule </property><sum>
          <product><value> -1 </value><property> fwjsb/ap/rudder/k-beta </property><property> aero/beta-rad </property></product>
          <product><property> fwjsb/ap/rudder/k-r </property>
                   <difference><property> fwjsb/ap/sampled/r-rad_sec </property><property> fwjsb/ap/rudder/turn-rate </property></difference></product>
          <product><value> -1 </value><property> fwjsb/ap/rudder/k-p </property><property> fwjsb/ap/sampled/p-rad_sec </property></product>
          <product><value> -1 </value><property> fwjsb/ap/rudder/integral-state </property></product></sum></product></function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/rudder-cmd-norm </output>
      </fcs_function>
      <!-- elevator from pitch -->
      <fcs_function name="fwjsb/ap/elevator/error">
        <function><difference><property> fwjsb/ap/theta-cmd-rad </property><property> fwjsb/ap/sampled/theta-rad </property></difference></function>
      </fcs_function>
      <fcs_function name="fwjsb/ap/elevator/integral">
        <function><max><product><value> -1 </value><property> fwjsb/ap/elevator/limit </property></product>
          <min><property> fwjsb/ap/elevator/limit </property>
               <sum><property> fwjsb/ap/elevator/integral-state </property>
                    <product><property> fwjsb/ap/elevator/k-i </property><property> fwjsb/ap/elevator/error </property>
                             <property> simulation/dt </property></product></sum></min></max></function>
        <output> fwjsb/ap/elevator/integral-state </output>
      </fcs_function>
      <fcs_function name="fwjsb/ap/elevator/command">
        <function><product><value> -1 </value><property> fwjsb/ap/schedule </property><sum>
          <product><property> fwjsb/ap/elevator/k-theta </property><property> fwjsb/ap/elevator/error </property></product>
          <product><property> fwjsb/ap/elevator/k-q </property>
                   <difference><property> fwjsb/ap/q-cmd-rad_sec </property><property> fwjsb/ap/sampled/q-rad_sec </property></difference></product>
          <property> fwjsb/ap/elevator/integral-state </property></sum></product></function>
        <clipto><min> -1 </min><max> 1 </max></clipto>
        <output> fcs/elevator-cmd-norm </output>
      </fcs_function>
      <!-- throttle from thrust: fwjsb's feed-forward (set at the guidance rate) + integral on measured thrust -->
      <fcs_function name="fwjsb/ap/throttle/integral">
        <function><max><product><value> -1 </value><property> fwjsb/ap/throttle/limit </property></product>
          <min><property> fwjsb/ap/throttle/limit </property>
               <sum><property> fwjsb/ap/throttle/integral-state </property>
                    <product><property> fwjsb/ap/throttle/k-i </property>
                             <difference><property> fwjsb/ap/thrust-cmd-n </property>
                                         <product><property> propulsion/engine/thrust-lbs </property><value> 4.4482216152605 </value></product></difference>
                             <property> simulation/dt </property></product></sum></min></max></function>
        <output> fwjsb/ap/throttle/integral-state </output>
      </fcs_function>
      <fcs_function name="fwjsb/ap/throttle/command">
        <function><max><property> fwjsb/ap/throttle-min </property>
          <min><property> fwjsb/ap/throttle-max </property>
               <max><value> 0 </value><min><value> 1 </value>
                    <sum><property> fwjsb/ap/throttle-ff </property><property> fwjsb/ap/throttle/integral-state </property></sum></min></max></min></max></function>
        <output> fcs/throttle-cmd-norm </output>
        <output> fcs/throttle-pos-norm </output>
      </fcs_function>
      <!-- Sample attitude and body rates for the next step's loops. Inside fdm.run() JSBSim propagates first, so
           the components above would otherwise see this step's new attitude, while air data (alpha, beta, qbar,
           airspeed) and thrust are still the last step's. With the samples, every input is the state at the end
           of the last fdm.run(): exactly what the Python loops, called between runs, see. -->
      <fcs_function name="fwjsb/ap/sampled/phi-rad"><function><sum><property> attitude/phi-rad </property>
        <property> fwjsb/ap/sensor-error/phi-rad </property></sum></function></fcs_function>
      <fcs_function name="fwjsb/ap/sampled/theta-rad"><function><sum><property> attitude/theta-rad </property>
        <property> fwjsb/ap/sensor-error/theta-rad </property></sum></function></fcs_function>
      <fcs_function name="fwjsb/ap/sampled/p-rad_sec"><function><sum><property> velocities/p-rad_sec </property>
        <property> fwjsb/ap/sensor-error/p-rad_sec </property></sum></function></fcs_function>
      <fcs_function name="fwjsb/ap/sampled/q-rad_sec"><function><sum><property> velocities/q-rad_sec </property>
        <property> fwjsb/ap/sensor-error/q-rad_sec </property></sum></function></fcs_function>
      <fcs_function name="fwjsb/ap/sampled/r-rad_sec"><function><sum><property> velocities/r-rad_sec </property>
        <property> fwjsb/ap/sensor-error/r-rad_sec </property></sum></function></fcs_function>
    </channel>
  </system>

  <flight_control name="uav3kg servos">
    <!-- Command (normalised, -1..1) + trim -> surface angle -> servo (first-order lag of 50 ms
         and a 350 deg/s rate limit, typical of small digital servos). -->
    <channel name="Pitch">
      <summer name="fcs/pitch-sum">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/elevator-demand-rad">
        <input> fcs/pitch-sum </input>
        <range> <min> -0.4363 </min> <max> 0.4363 </max> </range>
      </aerosurface_scale>
      <actuator name="fcs/elevator-servo">
        <input> fcs/elevator-demand-rad </input>
        <lag> 20 </lag>
        <rate_limit> 6.1 </rate_limit>
        <output> fcs/elevator-pos-rad </output>
      </actuator>
    </channel>
    <channel name="Roll">
      <summer name="fcs/roll-sum">
        <input> fcs/aileron-cmd-norm </input>
        <input> fcs/roll-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/aileron-demand-rad">
        <input> fcs/roll-sum </input>
        <range> <min> -0.3491 </min> <max> 0.3491 </max> </range>
      </aerosurface_scale>
      <actuator name="fcs/aileron-servo">
        <input> fcs/aileron-demand-rad </input>
        <lag> 20 </lag>
        <rate_limit> 6.1 </rate_limit>
        <output> fcs/aileron-pos-rad </output>
      </actuator>
    </channel>
    <channel name="Yaw">
      <summer name="fcs/yaw-sum">
        <input> fcs/rudder-cmd-norm </input>
        <input> fcs/yaw-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/rudder-demand-rad">
        <input> fcs/yaw-sum </input>
        <range> <min> -0.4363 </min> <max> 0.4363 </max> </range>
      </aerosurface_scale>
      <actuator name="fcs/rudder-servo">
        <input> fcs/rudder-demand-rad </input>
        <lag> 20 </lag>
        <rate_limit> 6.1 </rate_limit>
        <output> fcs/rudder-pos-rad </output>
      </actuator>
    </channel>
  </flight_control>

  <aerodynamics>
    <!-- The range the trim routine may search for alpha (it defaults to a narrower band). -->
    <alphalimits unit="DEG"> <min> -10 </min> <max> 15 </max> </alphalimits>
    <!-- Lift coefficient of the whole airplane (symmetric section: C_L0 = 0). Linear with
         C_L_alpha = 4.6 /rad (Helmbold's finite-wing slope for AR 6.7, less ~2 % for the
         fuselage) up to 12 deg, C_L_max = 1.10 at 15 deg, then the post-stall fall to ~0.8 and
         the flat-plate hump near 45 deg. -->
    <function name="aero/coefficient/CL_alpha_table">
      <description>Lift coefficient due to angle of attack, with stall</description>
      <table>
        <independentVar lookup="row"> aero/alpha-deg </independentVar>
        <tableData>
          -90  0.000
          -45 -0.900
          -30 -0.750
          -20 -0.800
          -17 -0.950
          -15 -1.100
          -14 -1.080
          -12 -0.9634
            0  0.000
           12  0.9634
           14  1.080
           15  1.100
           17  0.950
           20  0.800
           30  0.750
           45  0.900
           90  0.000
        </tableData>
      </table>
    </function>
    <function name="aero/coefficient/CL_total">
      <description>Total lift coefficient: alpha table + pitch rate (CL_q = 6) + elevator (CL_de = 0.3)</description>
      <sum>
        <property> aero/coefficient/CL_alpha_table </property>
        <product> <value> 6.0 </value> <property> aero/ci2vel </property> <property> velocities/q-aero-rad_sec </property> </product>
        <product> <value> 0.3 </value> <property> fcs/elevator-pos-rad </property> </product>
      </sum>
    </function>
    <function name="aero/coefficient/CD_separation">
      <description>Drag rise past the stall (separated flow), towards the flat-plate value at 90 deg</description>
      <table>
        <independentVar lookup="row"> aero/alpha-deg </independentVar>
        <tableData>
          -90  1.30
          -45  1.00
          -20  0.25
          -14  0.02
          -12  0.00
           12  0.00
           14  0.02
           20  0.25
           45  1.00
           90  1.30
        </tableData>
      </table>
    </function>

    <axis name="LIFT">
      <function name="aero/force/lift">
        <description>Lift</description>
        <product> <property> aero/qbar-area </property> <property> aero/coefficient/CL_total </property> </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/drag_basic">
        <description>Zero-lift drag, C_D0 = 0.0235</description>
        <product> <property> aero/qbar-area </property> <value> 0.0235 </value> </product>
      </function>
      <function name="aero/force/drag_lift">
        <description>Lift-dependent drag k C_L^2: induced 1/(pi e AR) = 0.0596 (e = 0.8) + low-Re profile 0.041</description>
        <product>
          <property> aero/qbar-area </property> <value> 0.1006 </value>
          <property> aero/coefficient/CL_total </property> <property> aero/coefficient/CL_total </property>
        </product>
      </function>
      <function name="aero/force/drag_separation">
        <description>Separated-flow drag past the stall</description>
        <product> <property> aero/qbar-area </property> <property> aero/coefficient/CD_separation </property> </product>
      </function>
      <function name="aero/force/drag_beta">
        <description>Drag due to sideslip, 0.15 beta^2</description>
        <product> <property> aero/qbar-area </property> <value> 0.15 </value> <property> aero/beta-rad </property> <property> aero/beta-rad </property> </product>
      </function>
      <function name="aero/force/drag_elevator">
        <description>Drag due to elevator deflection, 0.03 |de|</description>
        <product> <property> aero/qbar-area </property> <value> 0.03 </value> <abs> <property> fcs/elevator-pos-rad </property> </abs> </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/side_beta">
        <description>Side force due to sideslip, CY_beta = -0.5</description>
        <product> <property> aero/qbar-area </property> <value> -0.5 </value> <property> aero/beta-rad </property> </product>
      </function>
      <function name="aero/force/side_rudder">
        <description>Side force due to rudder, CY_dr = 0.15</description>
        <product> <property> aero/qbar-area </property> <value> 0.15 </value> <property> fcs/rudder-pos-rad </property> </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/moment/roll_beta">
        <description>Dihedral effect, Cl_beta = -0.08</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.08 </value> <property> aero/beta-rad </property> </product>
      </function>
      <function name="aero/moment/roll_p">
        <description>Roll damping, Cl_p = -0.5</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.5 </value> <property> aero/bi2vel </property> <property> velocities/p-aero-rad_sec </property> </product>
      </function>
      <function name="aero/moment/roll_r">
        <description>Roll due to yaw rate, Cl_r = 0.15</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> 0.15 </value> <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> </product>
      </function>
      <function name="aero/moment/roll_aileron">
        <description>Aileron effectiveness, Cl_da = 0.15</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> 0.15 </value> <property> fcs/aileron-pos-rad </property> </product>
      </function>
      <function name="aero/moment/roll_rudder">
        <description>Roll due to rudder, Cl_dr = 0.005</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> 0.005 </value> <property> fcs/rudder-pos-rad </property> </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/pitch_zero">
        <description>Pitching moment at zero alpha from tail incidence, Cm_0 = 0.08 (trims at 6 deg)</description>
        <product> <property> aero/qbar-area </property> <property> metrics/cbarw-ft </property> <value> 0.08 </value> </product>
      </function>
      <function name="aero/moment/pitch_alpha">
        <description>Static stability, Cm_alpha = -0.8 (17 % static margin)</description>
        <product> <property> aero/qbar-area </property> <property> metrics/cbarw-ft </property> <value> -0.8 </value> <property> aero/alpha-rad </property> </product>
      </function>
      <function name="aero/moment/pitch_q">
        <description>Pitch damping, Cm_q = -12</description>
        <product> <property> aero/qbar-area </property> <property> metrics/cbarw-ft </property> <value> -12 </value> <property> aero/ci2vel </property> <property> velocities/q-aero-rad_sec </property> </product>
      </function>
      <function name="aero/moment/pitch_elevator">
        <description>Elevator effectiveness, Cm_de = -0.9</description>
        <product> <property> aero/qbar-area </property> <property> metrics/cbarw-ft </property> <value> -0.9 </value> <property> fcs/elevator-pos-rad </property> </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/moment/yaw_beta">
        <description>Weathercock stability, Cn_beta = 0.08</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> 0.08 </value> <property> aero/beta-rad </property> </product>
      </function>
      <function name="aero/moment/yaw_p">
        <description>Yaw due to roll rate, Cn_p = -0.05</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.05 </value> <property> aero/bi2vel </property> <property> velocities/p-aero-rad_sec </property> </product>
      </function>
      <function name="aero/moment/yaw_r">
        <description>Yaw damping, Cn_r = -0.15</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.15 </value> <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> </product>
      </function>
      <function name="aero/moment/yaw_aileron">
        <description>Adverse yaw, Cn_da = -0.01</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.01 </value> <property> fcs/aileron-pos-rad </property> </product>
      </function>
      <function name="aero/moment/yaw_rudder">
        <description>Rudder effectiveness, Cn_dr = -0.06</description>
        <product> <property> aero/qbar-area </property> <property> metrics/bw-ft </property> <value> -0.06 </value> <property> fcs/rudder-pos-rad </property> </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
