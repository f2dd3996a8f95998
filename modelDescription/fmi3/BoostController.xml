<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BoostController" instantiationToken="{2f043f83-538f-e631-6784-6714e58d589b}" description="Discrete boost pressure controller for WastegateEngine: feedforward map + speed-scheduled IMC PID (Thomasson et al., IFAC 2009, Sec. 3.2 and eq. 8) with a reference filter and integrator management" author="WastegateEngine developers" version="0.1.0" copyright="WastegateEngine developers" license="MIT" generationTool="boost-controller 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="BoostController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="kPa" factor="0.001"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="%"><BaseUnit factor="0.01"/></Unit>
    <Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000.0"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="%/Pa"><BaseUnit kg="-1" m="1" s="2" factor="0.01"/><DisplayUnit name="%/kPa" factor="1000.0"/></Unit>
    <Unit name="%/(Pa.s)"><BaseUnit kg="-1" m="1" s="1" factor="0.01"/><DisplayUnit name="%/(kPa.s)" factor="1000.0"/></Unit>
    <Unit name="%.s/Pa"><BaseUnit kg="-1" m="1" s="3" factor="0.01"/><DisplayUnit name="%.s/kPa" factor="1000.0"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="Pa" unit="Pa" displayUnit="kPa" nominal="100000.0"/>
    <Float64Type name="rpm" unit="rpm" nominal="3000.0"/>
    <Float64Type name="%" unit="%" nominal="50.0"/>
    <Float64Type name="%_2" unit="%" nominal="10.0"/>
    <Float64Type name="%/Pa" unit="%/Pa" displayUnit="%/kPa" nominal="0.001"/>
    <Float64Type name="%/(Pa.s)" unit="%/(Pa.s)" displayUnit="%/(kPa.s)" nominal="0.001"/>
    <Float64Type name="%.s/Pa" unit="%.s/Pa" displayUnit="%.s/kPa" nominal="0.0001"/>
    <Float64Type name="Pa_2" unit="Pa" displayUnit="kPa" nominal="1000.0"/>
    <Float64Type name="s_2" unit="s" displayUnit="ms" nominal="0.01"/>
    <Float64Type name="1" unit="1" nominal="0.1"/>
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
    <Float64 name="p_ref" valueReference="0" description="Boost pressure reference; clamped inside the controller to the range u_wg can reach at the current speed (less the tables&apos; margins)" causality="input" variability="continuous" declaredType="Pa" min="0.0" max="2000000.0" start="150000.0"/>
    <Float64 name="p_ac" valueReference="1" description="Measured boost pressure after the compressor (connect the engine&apos;s p_ac)" causality="input" variability="continuous" declaredType="Pa" min="0.0" max="2000000.0" start="150000.0"/>
    <Float64 name="speed" valueReference="2" description="Engine speed (schedules gains, feedforward and reachable range; held at the tables&apos; end speeds outside them)" causality="input" variability="continuous" declaredType="rpm" min="0.0" max="10000.0" start="2500.0"/>
    <Float64 name="u_wg" valueReference="3" description="Wastegate duty cycle command u_wg = min(max(u_ff + u_fb, u_min), u_max), or the seat duty while the approach cap holds it there (the boost would pass the clamped reference within the tables&apos; approach_horizon_s at its rate); connect to the engine&apos;s u_wg; held between samples" causality="output" variability="discrete" initial="calculated" declaredType="%" min="0.0" max="100.0"/>
    <Float64 name="u_ff" valueReference="4" description="Feedforward part: the steady-state duty of the filtered reference at the current speed" causality="output" variability="discrete" initial="calculated" declaredType="%" min="-1000.0" max="1000.0"/>
    <Float64 name="u_fb" valueReference="5" description="Feedback part Kp e + I + D (e = filtered reference - p_ac), with the integrator value that entered this sample" causality="output" variability="discrete" initial="calculated" declaredType="%_2" min="-1000000.0" max="1000000.0"/>
    <Float64 name="u_i" valueReference="6" description="Integrator state I after the last sample (frozen while the filtered reference moves or the output is beyond the authority; set back by what the approach cap takes off u_ff + u_fb)" causality="output" variability="discrete" initial="calculated" declaredType="%_2" min="-1000000.0" max="1000000.0"/>
    <Float64 name="Kp" valueReference="7" description="Active proportional gain (IMC, paper eq. 8, scheduled over speed)" causality="output" variability="discrete" initial="calculated" declaredType="%/Pa" min="-1.0" max="1.0"/>
    <Float64 name="Ki" valueReference="8" description="Active integral gain (IMC, paper eq. 8, scheduled over speed)" causality="output" variability="discrete" initial="calculated" declaredType="%/(Pa.s)" min="-1.0" max="1.0"/>
    <Float64 name="Kd" valueReference="9" description="Active derivative gain (IMC, paper eq. 8, scheduled over speed); acts on -p_ac through the omega_d low-pass" causality="output" variability="discrete" initial="calculated" declaredType="%.s/Pa" min="-1.0" max="1.0"/>
    <Float64 name="p_ref_filtered" valueReference="10" description="Filtered reference r_f that feedforward and PID track" causality="output" variability="discrete" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="p_ref_clamped" valueReference="11" description="Reference clamped to the reachable range r_c (the reference filter&apos;s input)" causality="output" variability="discrete" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="p_ref_excess" valueReference="12" description="How much the reference is clamped by: p_ref - p_ref_clamped; 0 while u_wg can reach p_ref, &gt; 0 above the steady boost of the shut wastegate less the tables&apos; ref_margin_high_kpa, &lt; 0 below the lowest steady boost plus ref_margin_low_kpa (a notice is logged once per excursion)" causality="output" variability="discrete" initial="calculated" declaredType="Pa_2" min="-2000000.0" max="2000000.0"/>
    <String name="tables" valueReference="13" description="Controller tables (JSON, schema boost-controller/4: feedforward map, K/zeta/T, lambda, integral factor and tau_ref per speed, filter constants): a file name in the FMU&apos;s resources/ or an absolute path. Written by `python -m validation calibrate`" causality="parameter" variability="fixed" initial="exact">
      <Start value="controller-baseline.json"/>
    </String>
    <Float64 name="Ts" valueReference="14" description="Sample time of the controller; not set explicitly = the tables&apos; Ts_s" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.0001" max="1.0" start="0.01"/>
    <Float64 name="u_wg_start" valueReference="15" description="Command the first sample starts from bumplessly (the duty the engine sits at when the run starts); not set explicitly = the feedforward of the start reference, clamped to the tables&apos; u_min-u_max" causality="parameter" variability="fixed" initial="exact" declaredType="%" min="0.0" max="100.0" start="16.719100276238695"/>
    <Float64 name="ff_error" valueReference="16" description="Robustness studies: the feedforward part made wrong by this fraction (0.1 = 10 % high) at references from ff_error_to on, right at ff_error_from, linear in between (everywhere if the two are equal); 0 = the exact map. The integrator&apos;s limits and the start output keep the exact map" causality="parameter" variability="fixed" initial="exact" declaredType="1" min="-0.9" max="0.9" start="0.0"/>
    <Float64 name="ff_error_from" valueReference="17" description="Reference at which the feedforward error is zero (see ff_error)" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="0.0" max="2000000.0" start="0.0"/>
    <Float64 name="ff_error_to" valueReference="18" description="Reference from which the feedforward error is the full ff_error (see ff_error)" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="0.0" max="2000000.0" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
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
  </ModelStructure>
</fmiModelDescription>
