<?xml version="1.0"?>
<!--
  Tu-204-120S-class twin: project flight model for the takeoff test stand.

  Written for this project from the public figures in /work/shared/AIRCRAFT_DATA.md and
  textbook estimates; it is not an edited copy of any bundled JSBSim aircraft and contains
  no manufacturer data.  It is meant to be physically consistent for takeoff work
  (ground roll, rotation, lift-off, first and second segment), not a certified model.

  Choices where sources disagree or are silent (all SI here; the XML is in JSBSim units):
  - MTOW 103,000 kg (-120/-120C; 110,750 kg is the Tu-214 / -200 class).
  - OEW 58,800 kg (upper end of the quoted 58,300-58,800 kg).
  - Engines RB211-535E4B, 191.7 kN static (E4 would be 178.4 kN), see engine file.
  - Wing 182.4 m^2, span 42.0 m (with winglets), AR 9.67; MAC chosen 5.20 m,
    LEMAC at x = 19.50 m (structural frame, x aft of the nose, z up, origin at the nose on
    the fuselage centre line).  AERORP = 0.25 MAC = 20.80 m.
  - Induced drag: k = 0.045 clean (OpenAP's 757 polar gives 0.049 at AR 7.9; the
    Tu-204's AR 9.7 + winglets would give ~0.04 at the same e; we kept close to OpenAP),
    k = 0.048 with takeoff flaps.  CD0 clean 0.021 (OpenAP 757), gear +0.016 (OpenAP).
  - Flaps 18 (+ slats): dCD0 +0.025; 1-g CLmax ~2.2 (fits the paper's VR), clean 1.45.
  - Longitudinal: neutral point ~0.57 MAC (Cm_alpha -1.7/rad about 0.25 MAC), flap
    nose-down Cm0 so that an aft-CG airplane does not rotate by itself on the runway.
    The stabilizer (fcs/pitch-trim-cmd-norm) is a separate all-moving surface:
    -1 = 17 deg leading-edge-down (nose-up), +1 = 4 deg nose-down.
  - Geometry: nose gear at 5.90 m, main bogeys at 22.88 m (0.65 MAC), track 7.8 m,
    engines at x 17.3 m, y +-5.6 m, 1.75 m below the fuselage centre line; fuselage centre
    line ~3.6 m above the runway; tail-strike point at x 37.5 m, 0.70 m below centre line
    (tail-strike pitch with mains on the ground ~11.5 deg).

  Sign conventions are JSBSim's: elevator-cmd -1 = full nose-up; rudder-cmd +1 = rudder
  trailing edge left = nose left; aileron-cmd +1 = roll right.
-->
<fdm_config name="tu204" version="2.0" release="BETA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author> takeoff-stand project </author>
    <filecreationdate> 2024-01-01 </filecreationdate>
    <version> 1.0 </version>
    <description> Tu-204-120S-class twin (project model) with 2 x RB211-535E4B </description>
    <note> Built from public figures and estimates; for takeoff studies only. </note>
  </fileheader>

  <metrics>
    <wingarea  unit="FT2"> 1963.34 </wingarea>   <!-- 182.4 m2 -->
    <wingspan  unit="FT">   137.80 </wingspan>   <!-- 42.0 m -->
    <wing_incidence unit="DEG"> 3.25 </wing_incidence>
    <chord     unit="FT">    17.06 </chord>      <!-- MAC 5.20 m -->
    <htailarea unit="FT2">  452.0 </htailarea>   <!-- ~42 m2 -->
    <htailarm  unit="FT">    64.6 </htailarm>    <!-- ~19.7 m -->
    <vtailarea unit="FT2">  366.0 </vtailarea>   <!-- ~34 m2 -->
    <vtailarm  unit="FT">    62.0 </vtailarm>
    <location name="AERORP" unit="IN">           <!-- 0.25 MAC: x 20.80 m, z -1.0 m -->
      <x> 818.9 </x> <y> 0.0 </y> <z> -39.4 </z>
    </location>
    <location name="EYEPOINT" unit="IN">
      <x> 120.0 </x> <y> -22.0 </y> <z> 30.0 </z>
    </location>
    <location name="VRP" unit="IN">
      <x> 0.0 </x> <y> 0.0 </y> <z> 0.0 </z>
    </location>
  </metrics>

  <mass_balance>
    <!-- empty airplane (OEW 58,800 kg), radii of gyration of a twin-jet transport
         (Roskam: Rx 0.25, Ry 0.38, Rz 0.46); payload and fuel add their own m*d^2 -->
    <ixx unit="SLUG*FT2"> 1195000 </ixx>
    <iyy unit="SLUG*FT2"> 3327000 </iyy>
    <izz unit="SLUG*FT2"> 4452000 </izz>
    <ixz unit="SLUG*FT2">       0 </ixz>
    <emptywt unit="LBS"> 129632 </emptywt>
    <location name="CG" unit="IN">               <!-- 0.32 MAC: x 21.164 m, z -0.25 m -->
      <x> 833.2 </x> <y> 0.0 </y> <z> -9.8 </z>
    </location>
    <pointmass name="payload_fwd">               <!-- forward cabin / cargo, x 9.0 m -->
      <weight unit="LBS"> 0.0 </weight>
      <location unit="IN"> <x> 354.3 </x> <y> 0.0 </y> <z> -23.6 </z> </location>
    </pointmass>
    <pointmass name="payload_aft">               <!-- aft cabin / cargo, x 35.0 m -->
      <weight unit="LBS"> 0.0 </weight>
      <location unit="IN"> <x> 1378.0 </x> <y> 0.0 </y> <z> -23.6 </z> </location>
    </pointmass>
  </mass_balance>

  <ground_reactions>
    <!-- contact z: uncompressed; static compression ~0.1 m nose, 0.1-0.25 m mains -->
    <contact type="BOGEY" name="NOSE">
      <location unit="IN"> <x> 232.3 </x> <y> 0.0 </y> <z> -144.9 </z> </location>
      <static_friction>  0.80 </static_friction>
      <dynamic_friction> 0.50 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT">            54000 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">         4500 </damping_coeff>
      <damping_coeff_rebound unit="LBS/FT/SEC"> 9000 </damping_coeff_rebound>
      <max_steer unit="DEG"> 10.0 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 1 </retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="IN"> <x> 900.8 </x> <y> -153.5 </y> <z> -147.6 </z> </location>
      <static_friction>  0.80 </static_friction>
      <dynamic_friction> 0.50 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT">            139000 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">         20000 </damping_coeff>
      <damping_coeff_rebound unit="LBS/FT/SEC"> 40000 </damping_coeff_rebound>
      <max_steer unit="DEG"> 0.0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 1 </retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="IN"> <x> 900.8 </x> <y> 153.5 </y> <z> -147.6 </z> </location>
      <static_friction>  0.80 </static_friction>
      <dynamic_friction> 0.50 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT">            139000 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">         20000 </damping_coeff>
      <damping_coeff_rebound unit="LBS/FT/SEC"> 40000 </damping_coeff_rebound>
      <max_steer unit="DEG"> 0.0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 1 </retractable>
    </contact>
    <!-- aft lower fuselage: tail strike is detected by gear/unit[3]/WOW -->
    <contact type="STRUCTURE" name="TAIL">
      <location unit="IN"> <x> 1476.4 </x> <y> 0.0 </y> <z> -27.6 </z> </location>
      <static_friction>  0.50 </static_friction>
      <dynamic_friction> 0.40 </dynamic_friction>
      <spring_coeff unit="LBS/FT">        300000 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">    30000 </damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <engine file="RB211-535E4B">   <!-- engine 0: left, the pilots' "engine 1" -->
      <feed> 0 </feed>
      <feed> 2 </feed>
      <thruster>
        <direct name="direct"/>
        <location unit="IN"> <x> 681.1 </x> <y> -220.5 </y> <z> -68.9 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
      </thruster>
    </engine>
    <engine file="RB211-535E4B">   <!-- engine 1: right -->
      <feed> 1 </feed>
      <feed> 2 </feed>
      <thruster>
        <direct name="direct"/>
        <location unit="IN"> <x> 681.1 </x> <y> 220.5 </y> <z> -68.9 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
      </thruster>
    </engine>
    <tank type="FUEL">   <!-- 0: left wing, 9,000 kg -->
      <location unit="IN"> <x> 850.4 </x> <y> -196.9 </y> <z> -39.4 </z> </location>
      <type> JET-A </type>
      <capacity unit="LBS"> 19842 </capacity>
      <contents unit="LBS">  3307 </contents>
    </tank>
    <tank type="FUEL">   <!-- 1: right wing, 9,000 kg -->
      <location unit="IN"> <x> 850.4 </x> <y> 196.9 </y> <z> -39.4 </z> </location>
      <type> JET-A </type>
      <capacity unit="LBS"> 19842 </capacity>
      <contents unit="LBS">  3307 </contents>
    </tank>
    <tank type="FUEL">   <!-- 2: centre, 14,800 kg -->
      <location unit="IN"> <x> 748.0 </x> <y> 0.0 </y> <z> -63.0 </z> </location>
      <type> JET-A </type>
      <capacity unit="LBS"> 32628 </capacity>
      <contents unit="LBS">     0 </contents>
    </tank>
  </propulsion>

  <!-- A dead engine (fuel cut off) in JSBSim's turbine gives zero thrust at once while its
       N1 runs down (time constant ~2 s).  These forces, applied at each engine and only
       while that engine is not running, add (a) the residual thrust of the run-down,
       milthrust * MilThrust * ((N1 - N1idle)/(100 - N1idle))^2, and (b) the windmill
       drag of the fan, 0.35 * qbar * inlet area (fan 1.89 m: 30.3 ft2). -->
  <external_reactions>
    <force name="engine0-dead" frame="BODY">
      <location unit="IN"> <x> 681.1 </x> <y> -220.5 </y> <z> -68.9 </z> </location>
      <direction> <x> 1.0 </x> <y> 0.0 </y> <z> 0.0 </z> </direction>
      <function>
        <product>
          <difference>
            <value>1.0</value>
            <property>propulsion/engine[0]/set-running</property>
          </difference>
          <difference>
            <product>
              <value>43100.0</value>
              <property>propulsion/engine[0]/MilThrust</property>
              <pow>
                <max>
                  <value>0.0</value>
                  <quotient>
                    <difference>
                      <property>propulsion/engine[0]/n1</property>
                      <value>25.0</value>
                    </difference>
                    <value>75.0</value>
                  </quotient>
                </max>
                <value>2.0</value>
              </pow>
            </product>
            <product>
              <value>10.6</value>  <!-- 0.35 * 30.3 ft2 -->
              <property>aero/qbar-psf</property>
            </product>
          </difference>
        </product>
      </function>
    </force>
    <force name="engine1-dead" frame="BODY">
      <location unit="IN"> <x> 681.1 </x> <y> 220.5 </y> <z> -68.9 </z> </location>
      <direction> <x> 1.0 </x> <y> 0.0 </y> <z> 0.0 </z> </direction>
      <function>
        <product>
          <difference>
            <value>1.0</value>
            <property>propulsion/engine[1]/set-running</property>
          </difference>
          <difference>
            <product>
              <value>43100.0</value>
              <property>propulsion/engine[1]/MilThrust</property>
              <pow>
                <max>
                  <value>0.0</value>
                  <quotient>
                    <difference>
                      <property>propulsion/engine[1]/n1</property>
                      <value>25.0</value>
                    </difference>
                    <value>75.0</value>
                  </quotient>
                </max>
                <value>2.0</value>
              </pow>
            </product>
            <product>
              <value>10.6</value>
              <property>aero/qbar-psf</property>
            </product>
          </difference>
        </product>
      </function>
    </force>
    <!-- Thrust scatter: the engines as installed deliver (1 + stand/thrust-deviation) times
         the model's thrust (the scenario's engines.thrust_factor), applied at each engine
         along its thrust axis so the pitching and yawing moments follow the thrust. -->
    <force name="engine0-thrust-scatter" frame="BODY">
      <location unit="IN"> <x> 681.1 </x> <y> -220.5 </y> <z> -68.9 </z> </location>
      <direction> <x> 1.0 </x> <y> 0.0 </y> <z> 0.0 </z> </direction>
      <function>
        <product>
          <property>stand/thrust-deviation</property>
          <property>propulsion/engine[0]/thrust-lbs</property>
        </product>
      </function>
    </force>
    <force name="engine1-thrust-scatter" frame="BODY">
      <location unit="IN"> <x> 681.1 </x> <y> 220.5 </y> <z> -68.9 </z> </location>
      <direction> <x> 1.0 </x> <y> 0.0 </y> <z> 0.0 </z> </direction>
      <function>
        <product>
          <property>stand/thrust-deviation</property>
          <property>propulsion/engine[1]/thrust-lbs</property>
        </product>
      </function>
    </force>
  </external_reactions>

  <system name="stand">
    <!-- Set by the stand before a run: engines.thrust_factor - 1 -->
    <property value="0.0">stand/thrust-deviation</property>
  </system>

  <flight_control name="tu204 FCS">

    <channel name="Pitch">
      <!-- elevator: -1 = 30 deg trailing edge up (nose-up), +1 = 20 deg down -->
      <aerosurface_scale name="fcs/elevator-pos-rad">
        <input>fcs/elevator-cmd-norm</input>
        <domain> <min>-1</min> <max>1</max> </domain>
        <range> <min>-0.5236</min> <max>0.3491</max> </range>
        <output>fcs/elevator-pos-rad</output>
      </aerosurface_scale>
      <aerosurface_scale name="fcs/elevator-pos-norm">
        <input>fcs/elevator-pos-rad</input>
        <domain> <min>-0.5236</min> <max>0.3491</max> </domain>
        <range> <min>-1</min> <max>1</max> </range>
        <output>fcs/elevator-pos-norm</output>
      </aerosurface_scale>
      <!-- trimmable stabilizer: -1 = 17 deg nose-up, +1 = 4 deg nose-down (set directly) -->
      <aerosurface_scale name="fcs/stabilizer-pos-rad">
        <input>fcs/pitch-trim-cmd-norm</input>
        <domain> <min>-1</min> <max>1</max> </domain>
        <range> <min>-0.2967</min> <max>0.0698</max> </range>
        <output>fcs/stabilizer-pos-rad</output>
      </aerosurface_scale>
    </channel>

    <channel name="Roll">
      <summer name="fcs/roll-trim-sum">
        <input>fcs/aileron-cmd-norm</input>
        <input>fcs/roll-trim-cmd-norm</input>
        <clipto> <min>-1</min> <max>1</max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/left-aileron-pos-rad">
        <input>fcs/roll-trim-sum</input>
        <range> <min>-0.3491</min> <max>0.3491</max> </range>
        <output>fcs/left-aileron-pos-rad</output>
      </aerosurface_scale>
      <aerosurface_scale name="fcs/right-aileron-pos-rad">
        <input>-fcs/roll-trim-sum</input>
        <range> <min>-0.3491</min> <max>0.3491</max> </range>
        <output>fcs/right-aileron-pos-rad</output>
      </aerosurface_scale>
    </channel>

    <channel name="Yaw">
      <!-- yaw damper: airborne only, washed-out yaw rate -->
      <washout_filter name="fcs/yaw-rate-washout">
        <input>velocities/r-aero-rad_sec</input>
        <c1> 0.333 </c1>
      </washout_filter>
      <fcs_function name="fcs/yaw-damper-cmd">
        <function>
          <product>
            <value>2.0</value>
            <property>fcs/yaw-rate-washout</property>
            <table>  <!-- airborne only (not gear/wow: it stays set for a gear retracted at IC) -->
              <independentVar>position/h-agl-ft</independentVar>
              <tableData>
                 10.0  0.0
                 20.0  1.0
              </tableData>
            </table>
          </product>
        </function>
        <clipto> <min>-0.3</min> <max>0.3</max> </clipto>
      </fcs_function>
      <summer name="fcs/rudder-sum">
        <input>fcs/rudder-cmd-norm</input>
        <input>fcs/yaw-trim-cmd-norm</input>
        <input>fcs/yaw-damper-cmd</input>
        <clipto> <min>-1</min> <max>1</max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/rudder-pos-rad">
        <input>fcs/rudder-sum</input>
        <range> <min>-0.5236</min> <max>0.5236</max> </range>
        <output>fcs/rudder-pos-rad</output>
      </aerosurface_scale>
    </channel>

    <channel name="Flaps">
      <!-- detents 0/18/28/37 deg = cmd 0 / 0.4865 / 0.7568 / 1.0; slats follow any flap -->
      <!-- at initialisation (sim time 0) the flaps are put at the command at once; the
           kinematic below reads its output back, so later moves run at the flap rate -->
      <switch name="fcs/flap-init">
        <default value="fcs/flap-pos-norm"/>
        <test value="fcs/flap-cmd-norm">
          simulation/sim-time-sec LT 0.0001
        </test>
        <output>fcs/flap-pos-norm</output>
      </switch>
      <kinematic name="fcs/flap-kinematic">
        <input>fcs/flap-cmd-norm</input>
        <traverse>
          <setting> <position> 0.0000 </position> <time> 0.0 </time> </setting>
          <setting> <position> 0.4865 </position> <time> 12.0 </time> </setting>
          <setting> <position> 0.7568 </position> <time> 7.0 </time> </setting>
          <setting> <position> 1.0000 </position> <time> 7.0 </time> </setting>
        </traverse>
        <output>fcs/flap-pos-norm</output>
      </kinematic>
      <pure_gain name="fcs/flap-deg">
        <input>fcs/flap-pos-norm</input>
        <gain> 37.0 </gain>
        <output>fcs/flap-pos-deg</output>
      </pure_gain>
      <fcs_function name="fcs/slat-pos-norm">
        <function>
          <table>
            <independentVar>fcs/flap-pos-norm</independentVar>
            <tableData>
              0.00  0.0
              0.15  1.0
            </tableData>
          </table>
        </function>
      </fcs_function>
    </channel>

    <channel name="Landing Gear">
      <kinematic name="fcs/gear-kinematic">
        <input>gear/gear-cmd-norm</input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> 1 </position> <time> 8 </time> </setting>
        </traverse>
        <output>gear/gear-pos-norm</output>
      </kinematic>
    </channel>

    <channel name="Spoilers">
      <kinematic name="fcs/speedbrake-kinematic">
        <input>fcs/speedbrake-cmd-norm</input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> 1 </position> <time> 1.5 </time> </setting>
        </traverse>
        <output>fcs/speedbrake-pos-norm</output>
      </kinematic>
      <kinematic name="fcs/spoiler-kinematic">
        <input>fcs/spoiler-cmd-norm</input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> 1 </position> <time> 1.0 </time> </setting>
        </traverse>
        <output>fcs/spoiler-pos-norm</output>
      </kinematic>
    </channel>

  </flight_control>

  <aerodynamics>

    <!-- ground effect (wing ~3 m above the runway at rest: h/b ~0.08) -->
    <function name="aero/function/kCLge">
      <description>Lift factor in ground effect</description>
      <table>
        <independentVar>aero/h_b-mac-ft</independentVar>
        <tableData>
          0.00  1.110
          0.05  1.095
          0.10  1.065
          0.15  1.042
          0.20  1.028
          0.30  1.013
          0.50  1.004
          0.80  1.000
        </tableData>
      </table>
    </function>
    <function name="aero/function/kCDige">
      <description>Induced drag factor in ground effect, (16h/b)^2/(1+(16h/b)^2)</description>
      <table>
        <independentVar>aero/h_b-mac-ft</independentVar>
        <tableData>
          0.000  0.250
          0.050  0.390
          0.075  0.590
          0.100  0.719
          0.150  0.852
          0.200  0.911
          0.300  0.958
          0.500  0.985
          1.000  1.000
        </tableData>
      </table>
    </function>

    <!-- wing-body-tail lift, elevator and stabilizer at zero, free air; flaps shift the
         lift curve up (double-slotted: dCL ~0.62 at 18 deg), slats delay the stall;
         body alpha (wing incidence 3.25 deg included), column = flap deg (slats with flap) -->
    <function name="aero/function/CL-basic">
      <table>
        <independentVar lookup="row">aero/alpha-deg</independentVar>
        <independentVar lookup="column">fcs/flap-pos-deg</independentVar>
        <tableData>
                   0.0     18.0    28.0    37.0
           -90.0   0.000   0.000   0.000   0.000
           -20.0  -0.700  -0.500  -0.350  -0.200
           -10.0  -0.500  -0.200   0.000   0.200
            -5.0  -0.050   0.565   0.765   0.964
             0.0   0.400   1.018   1.218   1.418
             4.0   0.763   1.381   1.580   1.780
             8.0   1.126   1.742   1.942   2.141
            10.0   1.290   1.922   2.122   2.322
            11.0   1.360   2.015   2.213   2.411
            12.0   1.450   2.106   2.302   2.496
            13.0   1.510   2.196   2.385   2.564
            14.0   1.520   2.278   2.447   2.597
            15.0   1.450   2.336   2.474   2.610
            15.5   1.390   2.351   2.480   2.600
            16.0   1.330   2.360   2.470   2.570
            17.0   1.200   2.320   2.390   2.450
            18.0   1.100   2.200   2.260   2.330
            20.0   0.980   1.960   2.040   2.130
            24.0   0.920   1.640   1.780   1.800
            30.0   0.950   1.380   1.400   1.420
            45.0   0.900   1.100   1.100   1.100
            90.0   0.000   0.000   0.000   0.000
        </tableData>
      </table>
    </function>

    <function name="aero/function/CL-total">
      <description>Total lift coefficient (ground effect, controls, spoilers, q)</description>
      <sum>
        <product>
          <property>aero/function/CL-basic</property>
          <property>aero/function/kCLge</property>
        </product>
        <product> <value>0.36</value> <property>fcs/elevator-pos-rad</property> </product>
        <product> <value>0.67</value> <property>fcs/stabilizer-pos-rad</property> </product>
        <product>
          <value>6.0</value>
          <property>aero/ci2vel</property>
          <property>velocities/q-aero-rad_sec</property>
        </product>
        <!-- ground spoilers: lift dump; flight spoilers (speedbrake) -->
        <product> <value>-0.75</value> <property>fcs/spoiler-pos-norm</property> </product>
        <product> <value>-0.15</value> <property>fcs/speedbrake-pos-norm</property> </product>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/lift">
        <description>Lift</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/function/CL-total</property>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/drag-parasite">
        <description>Zero-lift drag: clean 0.021 + flaps/slats</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar>fcs/flap-pos-deg</independentVar>
            <tableData>
               0.0  0.0210
              18.0  0.0460
              28.0  0.0680
              37.0  0.1000
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/force/drag-stall">
        <description>Extra profile drag at high alpha (separation)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar>aero/alpha-deg</independentVar>
            <tableData>
              -90.0  1.50
              -30.0  0.35
              -15.0  0.02
              -10.0  0.00
               14.0  0.00
               18.0  0.03
               24.0  0.12
               30.0  0.30
               45.0  0.80
               90.0  1.50
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/force/drag-induced">
        <description>Induced drag k CL^2, reduced in ground effect</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/function/kCDige</property>
          <property>aero/function/CL-total</property>
          <property>aero/function/CL-total</property>
          <table>
            <independentVar>fcs/flap-pos-deg</independentVar>
            <tableData>
               0.0  0.045
              18.0  0.048
              28.0  0.050
              37.0  0.052
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/force/drag-gear">
        <description>Landing gear, dCD 0.016 (OpenAP)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>gear/gear-pos-norm</property>
          <value>0.016</value>
        </product>
      </function>
      <function name="aero/force/drag-spoilers">
        <description>Ground spoilers 0.06, speedbrake 0.035</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <sum>
            <product> <value>0.060</value> <property>fcs/spoiler-pos-norm</property> </product>
            <product> <value>0.035</value> <property>fcs/speedbrake-pos-norm</property> </product>
          </sum>
        </product>
      </function>
      <function name="aero/force/drag-controls-beta">
        <description>Sideslip and control-deflection drag</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <sum>
            <product>
              <value>0.60</value>
              <property>aero/beta-rad</property>
              <property>aero/beta-rad</property>
            </product>
            <product> <value>0.030</value> <property>fcs/mag-elevator-pos-rad</property> </product>
            <product> <value>0.030</value> <property>fcs/mag-rudder-pos-rad</property> </product>
          </sum>
        </product>
      </function>
      <function name="aero/force/drag-mach">
        <description>Wave drag</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar>velocities/mach</independentVar>
            <tableData>
              0.00  0.000
              0.76  0.000
              0.80  0.002
              0.85  0.010
              0.90  0.030
              1.00  0.060
            </tableData>
          </table>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/side">
        <description>Side force: CYb -0.90, CYdr +0.20</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <sum>
            <product> <value>-0.90</value> <property>aero/beta-rad</property> </product>
            <product> <value>0.20</value> <property>fcs/rudder-pos-rad</property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/moment/roll">
        <description>Clb -0.13, Clp -0.45, Clr 0.25, Clda 0.13, Cldr 0.015</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <sum>
            <product> <value>-0.13</value> <property>aero/beta-rad</property> </product>
            <product>
              <value>-0.45</value>
              <property>aero/bi2vel</property>
              <property>velocities/p-aero-rad_sec</property>
            </product>
            <product>
              <value>0.25</value>
              <property>aero/bi2vel</property>
              <property>velocities/r-aero-rad_sec</property>
            </product>
            <product> <value>0.13</value> <property>fcs/left-aileron-pos-rad</property> </product>
            <product> <value>0.015</value> <property>fcs/rudder-pos-rad</property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/pitch">
        <description>Pitching moment about AERORP (0.25 MAC)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <sum>
            <!-- zero-alpha moment: camber, flaps (nose-down), tail setting -->
            <table>
              <independentVar>fcs/flap-pos-deg</independentVar>
              <tableData>
                 0.0  -0.050
                18.0  -0.350
                28.0  -0.420
                37.0  -0.490
              </tableData>
            </table>
            <!-- static stability: -1.7/rad (NP ~0.57 MAC), nose-down break past stall -->
            <table>
              <independentVar>aero/alpha-rad</independentVar>
              <tableData>
                -1.570   2.000
                -0.350   0.595
                 0.000   0.000
                 0.260  -0.442
                 0.320  -0.600
                 0.500  -1.100
                 1.570  -2.000
              </tableData>
            </table>
            <product> <value>-1.40</value> <property>fcs/elevator-pos-rad</property> </product>
            <product> <value>-2.60</value> <property>fcs/stabilizer-pos-rad</property> </product>
            <product>
              <value>-28.0</value>
              <property>aero/ci2vel</property>
              <property>velocities/q-aero-rad_sec</property>
            </product>
            <product>
              <value>-9.0</value>
              <property>aero/ci2vel</property>
              <property>aero/alphadot-rad_sec</property>
            </product>
            <product> <value>0.02</value> <property>fcs/spoiler-pos-norm</property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/moment/yaw">
        <description>Cnb 0.16, Cnr -0.28, Cnp -0.06, Cnda -0.008, Cndr (rudder power)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <sum>
            <product> <value>0.16</value> <property>aero/beta-rad</property> </product>
            <product>
              <value>-0.28</value>
              <property>aero/bi2vel</property>
              <property>velocities/r-aero-rad_sec</property>
            </product>
            <product>
              <value>-0.06</value>
              <property>aero/bi2vel</property>
              <property>velocities/p-aero-rad_sec</property>
            </product>
            <product> <value>-0.008</value> <property>fcs/left-aileron-pos-rad</property> </product>
            <product> <value>-0.125</value> <property>fcs/rudder-pos-rad</property> </product>
          </sum>
        </product>
      </function>
    </axis>

  </aerodynamics>

</fdm_config>
