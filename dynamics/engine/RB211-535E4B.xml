<?xml version="1.0"?>
<!--
  Rolls-Royce RB211-535E4B, project model for the takeoff stand (Tu-204-120S-class twin).
  Written for this project from public figures (see /work/shared/AIRCRAFT_DATA.md); not
  derived from any bundled JSBSim engine file and not from manufacturer data.

  Rating: 191.7 kN (43,100 lbf) static, sea level, ISA, uninstalled.  This is the E4B
  rating (ICAO engine emissions databank as shipped in OpenAP), the one behind the
  published 1800 m field length of the Tu-204-120 at MTOW.  The plain E4 is rated
  178.4 kN (40,100 lbf); we chose the E4B figure.  Bypass ratio 4.1.

  Thrust model (JSBSim FGTurbine): full thrust = milthrust * MilThrust(), where
    MilThrust() = delta * L(M) * F(dT)
      delta  = atmosphere/delta, ambient pressure ratio: corrected thrust F/delta held
               constant inside the flat-rated band (simple corrected-parameter scaling);
      L(M)   = Mach lapse of a BPR~4 turbofan at take-off power, sea level, from
               Torenbeek's take-off thrust formula (Synthesis of Subsonic Airplane Design):
               L = 1 - 0.45 (1+B) M / sqrt((1+0.75 B) G) + (0.6 + 0.13 B/G) M^2 with
               B = 4.1, G = 0.9: 0.89 at M 0.1, 0.81 at M 0.2, 0.75 at M 0.3; beyond
               M 0.4 (outside the formula's range) a flat tail (used at all altitudes: the
               stand only flies low);
      F(dT)  = flat rating: 1 up to ISA+15 K, then -0.9 %/K.  dT is the ambient
               temperature minus the ISA temperature at the pressure altitude.
  Idle thrust about 4 % of static at M 0, falling with ram drag.
  Spool-up/down: JSBSim's turbine law (rate from the bypass ratio: 90/(4.1+3) %/s nominal,
  slower at low N2 and in thin air) - roughly 5-6 s from idle to ~95 % thrust.

  Fuel cutoff (propulsion/cutoff_cmd): FGTurbine drops the engine's own thrust to zero in
  one step while N1/N2 run down with a ~2 s time constant toward windmill speed.  The
  aircraft file (tu204.xml, external_reactions) adds the residual thrust of the run-down
  and the windmill drag of the dead engine from the engine's N1, so the net force decays
  over ~2-3 s and then becomes a small drag.
-->
<turbine_engine name="RB211-535E4B">
  <milthrust unit="LBS"> 43100.0 </milthrust>
  <bypassratio>     4.1 </bypassratio>
  <tsfc>            0.36 </tsfc>   <!-- lb/(lbf h) static; gives ~1.9 kg/s at take-off -->
  <bleed>           0.0 </bleed>   <!-- take-off with packs off / bleed in the rating -->
  <idlen1>         25.0 </idlen1>
  <idlen2>         60.0 </idlen2>
  <maxn1>         100.0 </maxn1>
  <maxn2>         100.0 </maxn2>
  <augmented>         0 </augmented>
  <injected>          0 </injected>

  <function name="IdleThrust">
    <description>Idle net thrust / milthrust: ~4 % static, ram drag eats it with speed</description>
    <product>
      <property>atmosphere/delta</property>
      <table>
        <independentVar lookup="row">velocities/mach</independentVar>
        <tableData>
          0.00  0.040
          0.10  0.032
          0.20  0.022
          0.30  0.012
          0.40  0.004
          0.60  0.000
        </tableData>
      </table>
    </product>
  </function>

  <function name="MilThrust">
    <description>Take-off thrust / milthrust: delta * Mach lapse * flat-rating factor</description>
    <product>
      <property>atmosphere/delta</property>
      <table>
        <independentVar lookup="row">velocities/mach</independentVar>
        <tableData>
          0.00  1.000
          0.05  0.943
          0.10  0.892
          0.15  0.847
          0.20  0.808
          0.25  0.775
          0.30  0.748
          0.40  0.711
          0.50  0.683
          0.60  0.662
          0.70  0.648
          0.80  0.638
          0.90  0.634
        </tableData>
      </table>
      <!-- flat rating: 1 - 0.009 * max(0, dT_isa_K - 15), floored at 0.5 -->
      <max>
        <value>0.5</value>
        <difference>
          <value>1.0</value>
          <product>
            <value>0.009</value>
            <max>
              <value>0.0</value>
              <difference>
                <!-- dT_isa in K = (T_R - (518.67 - 0.00356616 * h_p_ft)) / 1.8 -->
                <quotient>
                  <difference>
                    <property>atmosphere/T-R</property>
                    <difference>
                      <value>518.67</value>
                      <product>
                        <value>0.00356616</value>
                        <property>atmosphere/pressure-altitude</property>
                      </product>
                    </difference>
                  </difference>
                  <value>1.8</value>
                </quotient>
                <value>15.0</value>
              </difference>
            </max>
          </product>
        </difference>
      </max>
    </product>
  </function>

</turbine_engine>
