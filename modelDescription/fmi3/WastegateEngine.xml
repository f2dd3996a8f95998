<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="WastegateEngine" instantiationToken="{34614c14-7e77-5660-bd5c-11aa33948d25}" description="Turbocharged 2.0 L SI engine boost system: pneumatic wastegate actuator (Thomasson et al., IFAC 2009) in a 15-state mean value engine model" author="WastegateEngine developers" version="0.1.0" copyright="WastegateEngine developers" license="MIT" generationTool="wastegate-engine 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="WastegateEngine" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="true" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="WastegateEngine" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" maxOutputDerivativeOrder="0"/>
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
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="%" unit="%" nominal="50.0"/>
    <Float64Type name="rpm" unit="rpm" nominal="3000.0"/>
    <Float64Type name="Pa" unit="Pa" displayUnit="kPa" nominal="100000.0"/>
    <Float64Type name="%_2" unit="%" nominal="10.0"/>
    <Float64Type name="K" unit="K" displayUnit="degC" nominal="300.0"/>
    <Float64Type name="K_2" unit="K" displayUnit="degC" nominal="1000.0"/>
    <Float64Type name="rad/s" unit="rad/s" displayUnit="rpm" nominal="10000.0"/>
    <Float64Type name="kg/s" unit="kg/s" nominal="0.1"/>
    <Float64Type name="kg/s_2" unit="kg/s" nominal="0.01"/>
    <Float64Type name="N.m" unit="N.m" nominal="200.0"/>
    <Float64Type name="1" unit="1" nominal="1e-5"/>
    <Float64Type name="1_2" unit="1" nominal="1.0"/>
    <Float64Type name="m3" unit="m3" nominal="0.01"/>
    <Float64Type name="m3_2" unit="m3" nominal="0.001"/>
    <Float64Type name="m" unit="m" nominal="0.04"/>
    <Float64Type name="deg" unit="deg" nominal="10.0"/>
    <Float64Type name="kg.m2" unit="kg.m2" nominal="0.0001"/>
    <Float64Type name="N.m.s/rad" unit="N.m.s/rad" nominal="1e-6"/>
    <Float64Type name="rad/s_2" unit="rad/s" displayUnit="rpm" nominal="20000.0"/>
    <Float64Type name="m2" unit="m2" nominal="0.0001"/>
    <Float64Type name="%_3" unit="%" nominal="100.0"/>
    <Float64Type name="%/Pa" unit="%/Pa" nominal="0.001"/>
    <Float64Type name="Pa/rpm" unit="Pa/rpm" nominal="10.0"/>
    <Float64Type name="%_4" unit="%" nominal="5.0"/>
    <Float64Type name="1_3" unit="1" nominal="3.0"/>
    <Float64Type name="s_2" unit="s" nominal="0.25"/>
    <Float64Type name="Pa/s" unit="Pa/s" nominal="100000.0"/>
    <Float64Type name="K/s" unit="K/s" nominal="100.0"/>
    <Float64Type name="rad/s2" unit="rad/s2" nominal="10000.0"/>
    <Float64Type name="%/s" unit="%/s" nominal="100.0"/>
    <Float64Type name="s_3" unit="s" nominal="0.001"/>
  </TypeDefinitions>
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
    <Float64 name="time" valueReference="1000000" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="u_wg" valueReference="0" description="Wastegate duty cycle u_wg; higher closes the wastegate (more boost); below u_min p_wg = p_ac. Clamped to [0, 100] %" causality="input" variability="continuous" declaredType="%" min="0.0" max="100.0" start="30.0"/>
    <Float64 name="throttle" valueReference="1" description="Throttle position, % of full opening. Clamped to [0, 100] %" causality="input" variability="continuous" declaredType="%" min="0.0" max="100.0" start="100.0"/>
    <Float64 name="speed" valueReference="2" description="Engine speed (prescribed). Valid 1500-6000 rpm (a notice outside); clamped to [500, 7000] rpm" causality="input" variability="continuous" declaredType="rpm" min="500.0" max="7000.0" start="2500.0"/>
    <Float64 name="p_ac" valueReference="3" description="Boost pressure after the compressor p_ac = p_c (the controlled variable)" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="x_wg" valueReference="4" description="Wastegate position x_wg (0 = closed, 100 = fully open)" causality="output" variability="continuous" initial="calculated" declaredType="%_2" min="0.0" max="100.0"/>
    <Float64 name="p_wg" valueReference="5" description="Wastegate actuator pressure p_wg (paper eq. 4)" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="p_bc" valueReference="6" description="Pressure before the compressor p_bc = p_af" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="p_ic" valueReference="7" description="Pressure after the intercooler, before the throttle p_ic" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="p_im" valueReference="8" description="Intake manifold pressure p_im" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="T_im" valueReference="9" description="Intake manifold temperature T_im" causality="output" variability="continuous" initial="calculated" declaredType="K" min="0.0" max="3000.0"/>
    <Float64 name="p_em" valueReference="10" description="Exhaust manifold pressure p_em" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="T_em" valueReference="11" description="Exhaust manifold temperature T_em" causality="output" variability="continuous" initial="calculated" declaredType="K_2" min="0.0" max="3000.0"/>
    <Float64 name="omega_tc" valueReference="12" description="Turbocharger shaft speed omega_tc" causality="output" variability="continuous" initial="calculated" declaredType="rad/s" min="0.0" max="100000.0"/>
    <Float64 name="W_af" valueReference="13" description="Air mass flow through the air filter W_af" causality="output" variability="continuous" initial="calculated" declaredType="kg/s" min="-10.0" max="10.0"/>
    <Float64 name="W_c" valueReference="14" description="Compressor mass flow W_c" causality="output" variability="continuous" initial="calculated" declaredType="kg/s" min="-10.0" max="10.0"/>
    <Float64 name="W_wg" valueReference="15" description="Wastegate mass flow W_wg" causality="output" variability="continuous" initial="calculated" declaredType="kg/s_2" min="-10.0" max="10.0"/>
    <Float64 name="Tq_e" valueReference="16" description="Engine torque Tq_e" causality="output" variability="continuous" initial="calculated" declaredType="N.m" min="-10000.0" max="10000.0"/>
    <Float64 name="tolerance" valueReference="17" description="Relative tolerance of the internal stiff integrator; when the importer defines a tolerance (fmi2SetupExperiment, fmi3EnterInitializationMode), that one is used instead, whichever is set last" causality="parameter" variability="fixed" initial="exact" declaredType="1" min="1e-12" max="0.01" start="1e-5"/>
    <Boolean name="small_opening_correction" valueReference="18" description="Small-opening correction of the wastegate position (paper eqs. 2-3) on" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Boolean name="position_dynamics" valueReference="19" description="Wastegate position dynamics H(s) = (beta T s + 1)/(T s + 1)^2 (paper eq. 6) on; off = static position" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="p_amb" valueReference="20" description="Ambient pressure p_amb" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="50000.0" max="120000.0" start="101300.0"/>
    <Float64 name="T_amb" valueReference="21" description="Ambient temperature T_amb (also the intercooler coolant temperature)" causality="parameter" variability="fixed" initial="exact" declaredType="K" min="230.0" max="330.0" start="293.0"/>
    <Float64 name="lambda" valueReference="22" description="Air/fuel equivalence ratio lambda" causality="parameter" variability="fixed" initial="exact" declaredType="1_2" min="0.7" max="1.5" start="1.0"/>
    <Float64 name="V_af" valueReference="23" description="Volume after the air filter V_af" causality="parameter" variability="fixed" initial="exact" declaredType="m3" min="0.0005" max="0.1" start="0.015085"/>
    <Float64 name="V_c" valueReference="24" description="Volume after the compressor V_c" causality="parameter" variability="fixed" initial="exact" declaredType="m3" min="0.0005" max="0.1" start="0.006"/>
    <Float64 name="V_ic" valueReference="25" description="Volume after the intercooler V_ic" causality="parameter" variability="fixed" initial="exact" declaredType="m3" min="0.0005" max="0.1" start="0.0047"/>
    <Float64 name="V_im" valueReference="26" description="Intake manifold volume V_im" causality="parameter" variability="fixed" initial="exact" declaredType="m3_2" min="0.0005" max="0.1" start="0.0018"/>
    <Float64 name="V_em" valueReference="27" description="Exhaust manifold volume V_em" causality="parameter" variability="fixed" initial="exact" declaredType="m3_2" min="0.0005" max="0.1" start="0.00159"/>
    <Float64 name="V_es" valueReference="28" description="Exhaust system volume V_es" causality="parameter" variability="fixed" initial="exact" declaredType="m3" min="0.001" max="0.2" start="0.02"/>
    <Float64 name="D_c" valueReference="29" description="Compressor wheel diameter D_c" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.02" max="0.08" start="0.0394"/>
    <Float64 name="dtheta" valueReference="30" description="Spark advance from MBT (0 = MBT; negative = retard), eq. E18" causality="parameter" variability="fixed" initial="exact" declaredType="deg" min="-40.0" max="10.0" start="0.0"/>
    <Float64 name="D_t" valueReference="31" description="Turbine wheel diameter D_t" causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.02" max="0.08" start="0.0383"/>
    <Float64 name="J_tc" valueReference="32" description="Turbocharger inertia J_tc" causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" min="5e-6" max="0.001" start="3e-5"/>
    <Float64 name="xi_tc" valueReference="33" description="Turbo shaft friction coefficient xi_tc" causality="parameter" variability="fixed" initial="exact" declaredType="N.m.s/rad" min="0.0" max="0.001" start="9.7187e-7"/>
    <Float64 name="omega_max" valueReference="34" description="Maximum turbo speed omega_max (the state saturates there)" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s_2" min="1000.0" max="50000.0" start="22896.5"/>
    <Float64 name="CdA_wg" valueReference="35" description="Effective full-open wastegate area C_d,wg*A_wg,max (eq. E26)" causality="parameter" variability="fixed" initial="exact" declaredType="m2" min="0.0" max="0.01" start="0.00035"/>
    <Float64 name="u_min" valueReference="36" description="Duty cycle below which p_wg = p_ac (paper eq. 4)" causality="parameter" variability="fixed" initial="exact" declaredType="%_2" min="0.0" max="50.0" start="12.5"/>
    <Float64 name="u_max" valueReference="37" description="Duty cycle above which p_wg = p_bc (paper eq. 4)" causality="parameter" variability="fixed" initial="exact" declaredType="%_3" min="55.0" max="100.0" start="94.5"/>
    <Float64 name="kappa" valueReference="38" description="Shape of the p_wg parabola between u_min and u_max (0 = linear; eq. 4)" causality="parameter" variability="fixed" initial="exact" declaredType="1_2" min="-1.0" max="1.0" start="0.5"/>
    <Float64 name="k_wg" valueReference="39" description="Actuator gain k of the static position (paper eq. 1)" causality="parameter" variability="fixed" initial="exact" declaredType="%/Pa" min="0.0" max="0.01" start="0.0015"/>
    <Float64 name="p0_ref" valueReference="40" description="Actuator opening pressure p0 at low speed (paper eq. 1)" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="50000.0" max="500000.0" start="134000.0"/>
    <Float64 name="p0_slope" valueReference="41" description="Slope of p0(N) between n_p0_lo and n_p0_hi" causality="parameter" variability="fixed" initial="exact" declaredType="Pa/rpm" min="-1000.0" max="1000.0" start="-8.5"/>
    <Float64 name="A_wg" valueReference="42" description="Oscillation amplitude A of the small-opening correction (paper eqs. 2-3)" causality="parameter" variability="fixed" initial="exact" declaredType="%_4" min="0.0" max="50.0" start="5.0"/>
    <Float64 name="beta_wg" valueReference="43" description="Zero factor beta of the position dynamics H(s) (paper eq. 6); 1 = a first-order lag" causality="parameter" variability="fixed" initial="exact" declaredType="1_3" min="1.0" max="20.0" start="3.0"/>
    <Float64 name="T_wg" valueReference="44" description="Time constant T of the position dynamics H(s) (paper eq. 6)" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.001" max="10.0" start="0.25"/>
    <Float64 name="T_af" valueReference="45" description="Air filter volume temperature T_af (state)" causality="local" variability="continuous" initial="calculated" declaredType="K" min="0.0" max="3000.0"/>
    <Float64 name="T_c" valueReference="46" description="Compressor outlet volume temperature T_c (state)" causality="local" variability="continuous" initial="calculated" declaredType="K" min="0.0" max="3000.0"/>
    <Float64 name="T_ic" valueReference="47" description="Intercooler outlet volume temperature T_ic (state)" causality="local" variability="continuous" initial="calculated" declaredType="K" min="0.0" max="3000.0"/>
    <Float64 name="p_es" valueReference="48" description="Exhaust system pressure p_es (state)" causality="local" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="T_es" valueReference="49" description="Exhaust system temperature T_es (state)" causality="local" variability="continuous" initial="calculated" declaredType="K_2" min="0.0" max="3000.0"/>
    <Float64 name="z1_wg" valueReference="50" description="First lag of the actuator position dynamics z1 (state, eq. 6)" causality="local" variability="continuous" initial="calculated" declaredType="%_2" min="-1000.0" max="1000.0"/>
    <Float64 name="z2_wg" valueReference="51" description="Second lag of the actuator position dynamics z2 (state, eq. 6)" causality="local" variability="continuous" initial="calculated" declaredType="%_2" min="-1000.0" max="1000.0"/>
    <Float64 name="der(p_bc)" valueReference="52" description="Time derivative of p_bc = p_af" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="6"/>
    <Float64 name="der(T_af)" valueReference="53" description="Time derivative of T_af" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="45"/>
    <Float64 name="der(p_ac)" valueReference="54" description="Time derivative of p_ac = p_c" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="3"/>
    <Float64 name="der(T_c)" valueReference="55" description="Time derivative of T_c" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="46"/>
    <Float64 name="der(p_ic)" valueReference="56" description="Time derivative of p_ic" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="7"/>
    <Float64 name="der(T_ic)" valueReference="57" description="Time derivative of T_ic" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="47"/>
    <Float64 name="der(p_im)" valueReference="58" description="Time derivative of p_im" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="8"/>
    <Float64 name="der(T_im)" valueReference="59" description="Time derivative of T_im" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="9"/>
    <Float64 name="der(p_em)" valueReference="60" description="Time derivative of p_em" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="10"/>
    <Float64 name="der(T_em)" valueReference="61" description="Time derivative of T_em" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="11"/>
    <Float64 name="der(p_es)" valueReference="62" description="Time derivative of p_es" causality="local" variability="continuous" initial="calculated" declaredType="Pa/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="48"/>
    <Float64 name="der(T_es)" valueReference="63" description="Time derivative of T_es" causality="local" variability="continuous" initial="calculated" declaredType="K/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="49"/>
    <Float64 name="der(omega_tc)" valueReference="64" description="Time derivative of omega_tc" causality="local" variability="continuous" initial="calculated" declaredType="rad/s2" min="-1000000000000000.0" max="1000000000000000.0" derivative="12"/>
    <Float64 name="der(z1_wg)" valueReference="65" description="Time derivative of z1_wg" causality="local" variability="continuous" initial="calculated" declaredType="%/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="50"/>
    <Float64 name="der(z2_wg)" valueReference="66" description="Time derivative of z2_wg" causality="local" variability="continuous" initial="calculated" declaredType="%/s" min="-1000000000000000.0" max="1000000000000000.0" derivative="51"/>
    <Boolean name="fixed_cost_solver" valueReference="67" description="Fixed-cost integrator for real-time targets instead of the adaptive one: a DoStep of h runs ceil(h/fixed_step_size) ROS2 steps of equal work (5 RHS evaluations, 1 LU, 2 linear solves each; the Jacobian&apos;s p_ic and p_im columns refreshed every step, the others one group per step in turn), plus 1 evaluation for the outputs; no error control, no discard; a non-finite state is an error" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="fixed_step_size" valueReference="68" description="Largest internal step of the fixed-cost integrator (fixed_cost_solver = true); a DoStep of h takes ceil(h/fixed_step_size) equal steps" causality="parameter" variability="fixed" initial="exact" declaredType="s_3" min="1e-5" max="0.1" start="0.001"/>
    <Int32 name="solver_evaluations" valueReference="69" description="Right-hand-side evaluations of the last DoStep (an exact Jacobian counts as one, the outputs&apos; evaluation included): the work an integrator watches against its deadline" causality="local" variability="discrete" initial="calculated" min="0" max="2147483647"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="3"/>
    <Output valueReference="4" dependencies="0 2 3 6 50 51"/>
    <Output valueReference="5" dependencies="0 3 6"/>
    <Output valueReference="6" dependencies="6"/>
    <Output valueReference="7" dependencies="7"/>
    <Output valueReference="8" dependencies="8"/>
    <Output valueReference="9" dependencies="9"/>
    <Output valueReference="10" dependencies="10"/>
    <Output valueReference="11" dependencies="11"/>
    <Output valueReference="12" dependencies="12"/>
    <Output valueReference="13" dependencies="6 45"/>
    <Output valueReference="14" dependencies="3 6 12 45"/>
    <Output valueReference="15" dependencies="0 2 3 6 10 11 48 49 50 51"/>
    <Output valueReference="16" dependencies="2 8 9 10"/>
    <ContinuousStateDerivative valueReference="52" dependencies="3 6 12 45 46"/>
    <ContinuousStateDerivative valueReference="53" dependencies="3 6 12 45 46"/>
    <ContinuousStateDerivative valueReference="54" dependencies="3 6 7 12 45 46 47"/>
    <ContinuousStateDerivative valueReference="55" dependencies="3 6 7 12 45 46 47"/>
    <ContinuousStateDerivative valueReference="56" dependencies="1 3 7 8 9 46 47"/>
    <ContinuousStateDerivative valueReference="57" dependencies="1 3 7 8 9 46 47"/>
    <ContinuousStateDerivative valueReference="58" dependencies="1 2 7 8 9 10 47"/>
    <ContinuousStateDerivative valueReference="59" dependencies="1 2 7 8 9 10 47"/>
    <ContinuousStateDerivative valueReference="60" dependencies="0 2 3 6 8 9 10 11 12 48 49 50 51"/>
    <ContinuousStateDerivative valueReference="61" dependencies="0 2 3 6 8 9 10 11 12 48 49 50 51"/>
    <ContinuousStateDerivative valueReference="62" dependencies="0 2 3 6 10 11 12 48 49 50 51"/>
    <ContinuousStateDerivative valueReference="63" dependencies="0 2 3 6 10 11 12 48 49 50 51"/>
    <ContinuousStateDerivative valueReference="64" dependencies="3 6 10 11 12 45 48"/>
    <ContinuousStateDerivative valueReference="65" dependencies="0 2 3 6 50"/>
    <ContinuousStateDerivative valueReference="66" dependencies="50 51"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="51"/>
    <InitialUnknown valueReference="52"/>
    <InitialUnknown valueReference="53"/>
    <InitialUnknown valueReference="54"/>
    <InitialUnknown valueReference="55"/>
    <InitialUnknown valueReference="56"/>
    <InitialUnknown valueReference="57"/>
    <InitialUnknown valueReference="58"/>
    <InitialUnknown valueReference="59"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="63"/>
    <InitialUnknown valueReference="64"/>
    <InitialUnknown valueReference="65"/>
    <InitialUnknown valueReference="66"/>
  </ModelStructure>
</fmiModelDescription>
