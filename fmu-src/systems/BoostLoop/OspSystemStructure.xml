<?xml version="1.0" encoding="UTF-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
    <StartTime>0.0</StartTime>
    <BaseStepSize>0.001</BaseStepSize>
    <Algorithm>fixedStep</Algorithm>
    <Simulators>
        <Simulator name="reference" source="resources/BoostReference.fmu">
            <InitialValues>
                <InitialValue variable="p_ref_start"><Real value="150000"/></InitialValue>
                <InitialValue variable="p_ref_end"><Real value="180000"/></InitialValue>
                <InitialValue variable="p_ref_time"><Real value="1"/></InitialValue>
                <InitialValue variable="p_ref_ramp"><Real value="0"/></InitialValue>
                <InitialValue variable="speed_start"><Real value="2500"/></InitialValue>
                <InitialValue variable="speed_end"><Real value="2500"/></InitialValue>
            </InitialValues>
        </Simulator>
        <Simulator name="controller" source="resources/BoostController.fmu"/>
        <Simulator name="engine" source="resources/WastegateEngine.fmu">
            <InitialValues>
                <InitialValue variable="throttle"><Real value="100"/></InitialValue>
            </InitialValues>
        </Simulator>
    </Simulators>
    <Connections>
        <VariableConnection>
            <Variable simulator="reference" name="p_ref" causality="output"/>
            <Variable simulator="controller" name="p_ref" causality="input"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="reference" name="speed" causality="output"/>
            <Variable simulator="controller" name="speed" causality="input"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="reference" name="speed" causality="output"/>
            <Variable simulator="engine" name="speed" causality="input"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="engine" name="p_ac" causality="output"/>
            <Variable simulator="controller" name="p_ac" causality="input"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="controller" name="u_wg" causality="output"/>
            <Variable simulator="engine" name="u_wg" causality="input"/>
        </VariableConnection>
    </Connections>
</OspSystemStructure>
