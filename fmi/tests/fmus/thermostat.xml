<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Thermostat" guid="{thermostat-test}" generationTool="fsid test fixture" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="thermostat"/>
  <DefaultExperiment startTime="0" stopTime="86400" stepSize="60" tolerance="1e-8"/>
  <ModelVariables>
    <ScalarVariable name="T" valueReference="0" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="21"/></ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="Q" valueReference="2" causality="output" variability="continuous"><Real unit="W"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="3" causality="local" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="Ta" valueReference="4" causality="local" variability="discrete"><Real unit="degC"/></ScalarVariable>
    <ScalarVariable name="R" valueReference="5" causality="parameter" variability="fixed"><Real unit="K/W" start="0.01"/></ScalarVariable>
    <ScalarVariable name="C" valueReference="6" causality="parameter" variability="fixed"><Real unit="J/K" start="1e6"/></ScalarVariable>
    <ScalarVariable name="P" valueReference="7" causality="parameter" variability="fixed"><Real unit="W" start="2500"/></ScalarVariable>
    <ScalarVariable name="T_low" valueReference="8" causality="parameter" variability="fixed"><Real unit="degC" start="20"/></ScalarVariable>
    <ScalarVariable name="T_high" valueReference="9" causality="parameter" variability="fixed"><Real unit="degC" start="22"/></ScalarVariable>
    <ScalarVariable name="Ta0" valueReference="10" causality="parameter" variability="fixed"><Real unit="degC" start="5"/></ScalarVariable>
    <ScalarVariable name="Ta1" valueReference="11" causality="parameter" variability="fixed"><Real unit="degC" start="0"/></ScalarVariable>
    <ScalarVariable name="t_step" valueReference="12" causality="parameter" variability="fixed"><Real unit="s" start="5000"/></ScalarVariable>
    <ScalarVariable name="step_events" valueReference="13" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="t_step_event" valueReference="14" causality="parameter" variability="fixed"><Real unit="s" start="3000"/></ScalarVariable>
    <ScalarVariable name="T_out" valueReference="0" causality="output" variability="continuous"><Real unit="degC"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3"/><Unknown index="14"/><Unknown index="16"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
