<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BoostReference" instantiationToken="{cff2f2c1-44db-4800-4a69-84629cf7032a}" description="Set-point generator of a boost control experiment: boost reference p_ref and engine speed over time (step, ramp or piecewise-constant table)" author="WastegateEngine developers" version="0.1.0" copyright="WastegateEngine developers" license="MIT" generationTool="boost-reference 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="BoostReference" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="kPa" factor="0.001"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="Pa" unit="Pa" displayUnit="kPa" nominal="100000.0"/>
    <Float64Type name="rpm" unit="rpm" nominal="3000.0"/>
    <Float64Type name="s_2" unit="s" nominal="1.0"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Informational messages: mode changes, initialization"/>
    <Category name="logNotices" description="Notices that need no action, logged with status OK while the call returns OK: an input clamped to its declared range, the operating point outside the validated envelope, an output outside its declared range"/>
    <Category name="logStatusWarning" description="Warnings: the model&apos;s own warnings"/>
    <Category name="logStatusDiscard" description="Discarded steps"/>
    <Category name="logStatusError" description="Errors: illegal calls, invalid arguments (always logged)"/>
    <Category name="logStatusFatal" description="Fatal errors (always logged)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="7.0" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="p_ref" valueReference="0" description="Boost pressure reference p_ref (for the controller&apos;s p_ref input)" causality="output" variability="continuous" initial="calculated" declaredType="Pa" min="0.0" max="2000000.0"/>
    <Float64 name="speed" valueReference="1" description="Engine speed (for the engine&apos;s and the controller&apos;s speed inputs)" causality="output" variability="continuous" initial="calculated" declaredType="rpm" min="0.0" max="10000.0"/>
    <Float64 name="p_ref_start" valueReference="2" description="p_ref before p_ref_time" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="0.0" max="2000000.0" start="150000.0"/>
    <Float64 name="p_ref_end" valueReference="3" description="p_ref from p_ref_time + p_ref_ramp on" causality="parameter" variability="fixed" initial="exact" declaredType="Pa" min="0.0" max="2000000.0" start="150000.0"/>
    <Float64 name="p_ref_time" valueReference="4" description="When p_ref starts to change from p_ref_start to p_ref_end" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.0" max="10000000.0" start="0.0"/>
    <Float64 name="p_ref_ramp" valueReference="5" description="Duration of the linear ramp of p_ref (0 = a step at p_ref_time)" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.0" max="10000000.0" start="0.0"/>
    <String name="p_ref_table" valueReference="6" description="Piecewise-constant p_ref schedule &quot;t0 v0; t1 v1; ...&quot; (time in s, value in Pa, times increasing; v0 also before t0). Non-empty: replaces p_ref_start/_end/_time/_ramp" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <Float64 name="speed_start" valueReference="7" description="speed before speed_time" causality="parameter" variability="fixed" initial="exact" declaredType="rpm" min="0.0" max="10000.0" start="2500.0"/>
    <Float64 name="speed_end" valueReference="8" description="speed from speed_time + speed_ramp on" causality="parameter" variability="fixed" initial="exact" declaredType="rpm" min="0.0" max="10000.0" start="2500.0"/>
    <Float64 name="speed_time" valueReference="9" description="When speed starts to change from speed_start to speed_end" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.0" max="10000000.0" start="0.0"/>
    <Float64 name="speed_ramp" valueReference="10" description="Duration of the linear ramp of speed (0 = a step at speed_time)" causality="parameter" variability="fixed" initial="exact" declaredType="s_2" min="0.0" max="10000000.0" start="0.0"/>
    <String name="speed_table" valueReference="11" description="Piecewise-constant speed schedule &quot;t0 v0; t1 v1; ...&quot; (time in s, value in rpm, times increasing; v0 also before t0). Non-empty: replaces speed_start/_end/_time/_ramp" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>
