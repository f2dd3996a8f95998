<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BoostReference" guid="{cff2f2c1-44db-4800-4a69-84629cf7032a}" description="Set-point generator of a boost control experiment: boost reference p_ref and engine speed over time (step, ramp or piecewise-constant table)" author="WastegateEngine developers" version="0.1.0" copyright="WastegateEngine developers" license="MIT" generationTool="boost-reference 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BoostReference" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="kPa" factor="0.001"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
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
    <!-- 1 -->
    <ScalarVariable name="p_ref" valueReference="0" description="Boost pressure reference p_ref (for the controller&apos;s p_ref input)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="speed" valueReference="1" description="Engine speed (for the engine&apos;s and the controller&apos;s speed inputs)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rpm" min="0.0" max="10000.0" nominal="3000.0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="p_ref_start" valueReference="2" description="p_ref before p_ref_time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0" start="150000.0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="p_ref_end" valueReference="3" description="p_ref from p_ref_time + p_ref_ramp on" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="kPa" min="0.0" max="2000000.0" nominal="100000.0" start="150000.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="p_ref_time" valueReference="4" description="When p_ref starts to change from p_ref_start to p_ref_end" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000000.0" nominal="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="p_ref_ramp" valueReference="5" description="Duration of the linear ramp of p_ref (0 = a step at p_ref_time)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000000.0" nominal="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="p_ref_table" valueReference="6" description="Piecewise-constant p_ref schedule &quot;t0 v0; t1 v1; ...&quot; (time in s, value in Pa, times increasing; v0 also before t0). Non-empty: replaces p_ref_start/_end/_time/_ramp" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="speed_start" valueReference="7" description="speed before speed_time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rpm" min="0.0" max="10000.0" nominal="3000.0" start="2500.0"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="speed_end" valueReference="8" description="speed from speed_time + speed_ramp on" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rpm" min="0.0" max="10000.0" nominal="3000.0" start="2500.0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="speed_time" valueReference="9" description="When speed starts to change from speed_start to speed_end" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000000.0" nominal="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="speed_ramp" valueReference="10" description="Duration of the linear ramp of speed (0 = a step at speed_time)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000000.0" nominal="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="speed_table" valueReference="11" description="Piecewise-constant speed schedule &quot;t0 v0; t1 v1; ...&quot; (time in s, value in rpm, times increasing; v0 also before t0). Non-empty: replaces speed_start/_end/_time/_ramp" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
