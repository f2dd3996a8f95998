<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WastegateEngine" guid="{34614c14-7e77-5660-bd5c-11aa33948d25}" description="Turbocharged 2.0 L SI engine boost system: pneumatic wastegate actuator (Thomasson et al., IFAC 2009) in a 15-state mean value engine model" author="WastegateEngine developers" version="0.1.0" copyright="WastegateEngine developers" license="MIT" generationTool="wastegate-engine 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="WastegateEngine" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="WastegateEngine" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="kPa" factor="0.001"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="K"><BaseUnit K="1"/><DisplayUnit name="degC" factor="1.0" offset="-273.15"/></Unit>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="%"><BaseUnit factor="0.01"/></Unit>
    <Unit name="Pa/s"><BaseUnit kg="1" m="-1" s="-3"/><DisplayUnit name="kPa/s" factor="0.001"/></Unit>
    <Unit name="K/s"><BaseUnit s="-1" K="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="%/s"><BaseUnit s="-1" factor="0.01"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="kg/s"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000.0"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/><DisplayUnit name="l" factor="1000.0"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="%/Pa"><BaseUnit kg="-1" m="1" s="2" factor="0.01"/><DisplayUnit name="%/kPa" factor="1000.0"/></Unit>
    <Unit name="Pa/rpm"><BaseUnit kg="1" m="-1" s="-1" rad="-1" factor="9.549296585513721"/><DisplayUnit name="kPa/rpm" factor="0.001"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Informational messages: mode changes, initialization"/>
    <Category name="logNotices" description="Notices that need no action, logged with status OK while the call returns OK: an input clamped to its declared range, the operating point outside the validated envelope, an output outside its declared range"/>
    <Category name="logStatusWarning" description="Warnings: the model&apos;s own warnings"/>
    <Category name="logStatusDiscard" description="Discarded steps"/>
    <Category name="logStatusError" description="Errors: illegal calls, invalid arguments (always logged)"/>
    <Category name="logStatusFatal" description="Fatal errors (always logged)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" tolerance="1e-5" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="u_wg" valueReference="0" description="Wastegate duty cycle u_wg; higher closes the wastegate (more boost); below u_min p_wg = p_ac. Clamped to [0, 100] %" causality="input" variability="continuous">
      <Real unit="%" min="0.0" max="100.0" nominal="50.0" start="30.0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="throttle" valueReference="1" description="Throttle position, % of full opening. Clamped to [0, 100] %" causality="input" variability="continuous">
      <Real unit="%" min="0.0" max="100.0" nominal="50.0" start="100.0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="speed" valueReference="2" description="Engine speed (prescribed). Valid 1500-6000 rpm (a notice outside); clamped to [500, 7000] rpm" causality="input" variability="continuous">
      <Real unit="rpm" min="500.0" max="7000.0" nominal="3000.0" start="2500.0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="p_ac" valueReference="3" description="Boost pressure after the compressor p_ac = p_c (the controlled variable)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="x_wg" valueReference="4" description="Wastegate position x_wg (0 = closed, 100 = fully open)" causality="output" variability="continuous" initial="calculated">
      <Real unit="%" min="0.0" max="100.0" nominal="10.0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="p_wg" valueReference="5" description="Wastegate actuator pressure p_wg (paper eq. 4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="p_bc" valueReference="6" description="Pressure before the compressor p_bc = p_af" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="p_ic" valueReference="7" description="Pressure after the intercooler, before the throttle p_ic" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="p_im" valueReference="8" description="Intake manifold pressure p_im" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="T_im" valueReference="9" description="Intake manifold temperature T_im" causality="output" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="300.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="p_em" valueReference="10" description="Exhaust manifold pressure p_em" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="T_em" valueReference="11" description="Exhaust manifold temperature T_em" causality="output" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="1000.0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="omega_tc" valueReference="12" description="Turbocharger shaft speed omega_tc" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="rpm" min="0.0" max="100000.0" nominal="10000.0"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="W_af" valueReference="13" description="Air mass flow through the air filter W_af" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s" min="-10.0" max="10.0" nominal="0.1"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="W_c" valueReference="14" description="Compressor mass flow W_c" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s" min="-10.0" max="10.0" nominal="0.1"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="W_wg" valueReference="15" description="Wastegate mass flow W_wg" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s" min="-10.0" max="10.0" nominal="0.01"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="Tq_e" valueReference="16" description="Engine torque Tq_e" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m" min="-10000.0" max="10000.0" nominal="200.0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="tolerance" valueReference="17" description="Relative tolerance of the internal stiff integrator; when the importer defines a tolerance (fmi2SetupExperiment, fmi3EnterInitializationMode), that one is used instead, whichever is set last" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-12" max="0.01" nominal="1e-5" start="1e-5"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="small_opening_correction" valueReference="18" description="Small-opening correction of the wastegate position (paper eqs. 2-3) on" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="position_dynamics" valueReference="19" description="Wastegate position dynamics H(s) = (beta T s + 1)/(T s + 1)^2 (paper eq. 6) on; off = static position" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="p_amb" valueReference="20" description="Ambient pressure p_amb" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="kPa" min="50000.0" max="120000.0" nominal="100000.0" start="101300.0"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="T_amb" valueReference="21" description="Ambient temperature T_amb (also the intercooler coolant temperature)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" displayUnit="degC" min="230.0" max="330.0" nominal="300.0" start="293.0"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="lambda" valueReference="22" description="Air/fuel equivalence ratio lambda" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.7" max="1.5" nominal="1.0" start="1.0"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="V_af" valueReference="23" description="Volume after the air filter V_af" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.0005" max="0.1" nominal="0.01" start="0.015085"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="V_c" valueReference="24" description="Volume after the compressor V_c" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.0005" max="0.1" nominal="0.01" start="0.006"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="V_ic" valueReference="25" description="Volume after the intercooler V_ic" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.0005" max="0.1" nominal="0.01" start="0.0047"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="V_im" valueReference="26" description="Intake manifold volume V_im" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.0005" max="0.1" nominal="0.001" start="0.0018"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="V_em" valueReference="27" description="Exhaust manifold volume V_em" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.0005" max="0.1" nominal="0.001" start="0.00159"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="V_es" valueReference="28" description="Exhaust system volume V_es" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0.001" max="0.2" nominal="0.01" start="0.02"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="D_c" valueReference="29" description="Compressor wheel diameter D_c" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.02" max="0.08" nominal="0.04" start="0.0394"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="dtheta" valueReference="30" description="Spark advance from MBT (0 = MBT; negative = retard), eq. E18" causality="parameter" variability="fixed" initial="exact">
      <Real unit="deg" min="-40.0" max="10.0" nominal="10.0" start="0.0"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="D_t" valueReference="31" description="Turbine wheel diameter D_t" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.02" max="0.08" nominal="0.04" start="0.0383"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="J_tc" valueReference="32" description="Turbocharger inertia J_tc" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="5e-6" max="0.001" nominal="0.0001" start="3e-5"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="xi_tc" valueReference="33" description="Turbo shaft friction coefficient xi_tc" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0.0" max="0.001" nominal="1e-6" start="9.7187e-7"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="omega_max" valueReference="34" description="Maximum turbo speed omega_max (the state saturates there)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="1000.0" max="50000.0" nominal="20000.0" start="22896.5"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="CdA_wg" valueReference="35" description="Effective full-open wastegate area C_d,wg*A_wg,max (eq. E26)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="0.0" max="0.01" nominal="0.0001" start="0.00035"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="u_min" valueReference="36" description="Duty cycle below which p_wg = p_ac (paper eq. 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="%" min="0.0" max="50.0" nominal="10.0" start="12.5"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="u_max" valueReference="37" description="Duty cycle above which p_wg = p_bc (paper eq. 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="%" min="55.0" max="100.0" nominal="100.0" start="94.5"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="kappa" valueReference="38" description="Shape of the p_wg parabola between u_min and u_max (0 = linear; eq. 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1.0" max="1.0" nominal="1.0" start="0.5"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="k_wg" valueReference="39" description="Actuator gain k of the static position (paper eq. 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="%/Pa" min="0.0" max="0.01" nominal="0.001" start="0.0015"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="p0_ref" valueReference="40" description="Actuator opening pressure p0 at low speed (paper eq. 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="kPa" min="50000.0" max="500000.0" nominal="100000.0" start="134000.0"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="p0_slope" valueReference="41" description="Slope of p0(N) between n_p0_lo and n_p0_hi" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa/rpm" min="-1000.0" max="1000.0" nominal="10.0" start="-8.5"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="A_wg" valueReference="42" description="Oscillation amplitude A of the small-opening correction (paper eqs. 2-3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="%" min="0.0" max="50.0" nominal="5.0" start="5.0"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="beta_wg" valueReference="43" description="Zero factor beta of the position dynamics H(s) (paper eq. 6); 1 = a first-order lag" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1.0" max="20.0" nominal="3.0" start="3.0"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="T_wg" valueReference="44" description="Time constant T of the position dynamics H(s) (paper eq. 6)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" max="10.0" nominal="0.25" start="0.25"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="T_af" valueReference="45" description="Air filter volume temperature T_af (state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="300.0"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="T_c" valueReference="46" description="Compressor outlet volume temperature T_c (state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="300.0"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="T_ic" valueReference="47" description="Intercooler outlet volume temperature T_ic (state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="300.0"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="p_es" valueReference="48" description="Exhaust system pressure p_es (state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="T_es" valueReference="49" description="Exhaust system temperature T_es (state)" causality="local" variability="continuous" initial="calculated">
      <Real unit="K" displayUnit="degC" min="0.0" max="3000.0" nominal="1000.0"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="z1_wg" valueReference="50" description="First lag of the actuator position dynamics z1 (state, eq. 6)" causality="local" variability="continuous" initial="calculated">
      <Real unit="%" min="-1000.0" max="1000.0" nominal="10.0"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="z2_wg" valueReference="51" description="Second lag of the actuator position dynamics z2 (state, eq. 6)" causality="local" variability="continuous" initial="calculated">
      <Real unit="%" min="-1000.0" max="1000.0" nominal="10.0"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="der(p_bc)" valueReference="52" description="Time derivative of p_bc = p_af" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="7"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="der(T_af)" valueReference="53" description="Time derivative of T_af" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="46"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="der(p_ac)" valueReference="54" description="Time derivative of p_ac = p_c" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="4"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="der(T_c)" valueReference="55" description="Time derivative of T_c" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="47"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="der(p_ic)" valueReference="56" description="Time derivative of p_ic" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="8"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="der(T_ic)" valueReference="57" description="Time derivative of T_ic" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="48"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="der(p_im)" valueReference="58" description="Time derivative of p_im" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="9"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="der(T_im)" valueReference="59" description="Time derivative of T_im" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="10"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="der(p_em)" valueReference="60" description="Time derivative of p_em" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="11"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="der(T_em)" valueReference="61" description="Time derivative of T_em" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="12"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="der(p_es)" valueReference="62" description="Time derivative of p_es" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100000.0" derivative="49"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="der(T_es)" valueReference="63" description="Time derivative of T_es" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="50"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="der(omega_tc)" valueReference="64" description="Time derivative of omega_tc" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" min="-1000000000000000.0" max="1000000000000000.0" nominal="10000.0" derivative="13"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="der(z1_wg)" valueReference="65" description="Time derivative of z1_wg" causality="local" variability="continuous" initial="calculated">
      <Real unit="%/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="51"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="der(z2_wg)" valueReference="66" description="Time derivative of z2_wg" causality="local" variability="continuous" initial="calculated">
      <Real unit="%/s" min="-1000000000000000.0" max="1000000000000000.0" nominal="100.0" derivative="52"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="fixed_cost_solver" valueReference="67" description="Fixed-cost integrator for real-time targets instead of the adaptive one: a DoStep of h runs ceil(h/fixed_step_size) ROS2 steps of equal work (5 RHS evaluations, 1 LU, 2 linear solves each; the Jacobian&apos;s p_ic and p_im columns refreshed every step, the others one group per step in turn), plus 1 evaluation for the outputs; no error control, no discard; a non-finite state is an error" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="fixed_step_size" valueReference="68" description="Largest internal step of the fixed-cost integrator (fixed_cost_solver = true); a DoStep of h takes ceil(h/fixed_step_size) equal steps" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-5" max="0.1" nominal="0.001" start="0.001"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="solver_evaluations" valueReference="69" description="Right-hand-side evaluations of the last DoStep (an exact Jacobian counts as one, the outputs&apos; evaluation included): the work an integrator watches against its deadline" causality="local" variability="discrete" initial="calculated">
      <Integer min="0" max="2147483647"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="1 3 4 7 51 52"/>
      <Unknown index="6" dependencies="1 4 7"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="10"/>
      <Unknown index="11" dependencies="11"/>
      <Unknown index="12" dependencies="12"/>
      <Unknown index="13" dependencies="13"/>
      <Unknown index="14" dependencies="7 46"/>
      <Unknown index="15" dependencies="4 7 13 46"/>
      <Unknown index="16" dependencies="1 3 4 7 11 12 49 50 51 52"/>
      <Unknown index="17" dependencies="3 9 10 11"/>
    </Outputs>
    <Derivatives>
      <Unknown index="53" dependencies="4 7 13 46 47"/>
      <Unknown index="54" dependencies="4 7 13 46 47"/>
      <Unknown index="55" dependencies="4 7 8 13 46 47 48"/>
      <Unknown index="56" dependencies="4 7 8 13 46 47 48"/>
      <Unknown index="57" dependencies="2 4 8 9 10 47 48"/>
      <Unknown index="58" dependencies="2 4 8 9 10 47 48"/>
      <Unknown index="59" dependencies="2 3 8 9 10 11 48"/>
      <Unknown index="60" dependencies="2 3 8 9 10 11 48"/>
      <Unknown index="61" dependencies="1 3 4 7 9 10 11 12 13 49 50 51 52"/>
      <Unknown index="62" dependencies="1 3 4 7 9 10 11 12 13 49 50 51 52"/>
      <Unknown index="63" dependencies="1 3 4 7 11 12 13 49 50 51 52"/>
      <Unknown index="64" dependencies="1 3 4 7 11 12 13 49 50 51 52"/>
      <Unknown index="65" dependencies="4 7 11 12 13 46 49"/>
      <Unknown index="66" dependencies="1 3 4 7 51"/>
      <Unknown index="67" dependencies="51 52"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
