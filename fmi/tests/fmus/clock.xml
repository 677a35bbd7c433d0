<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Clock" guid="{clock-test}" generationTool="fsid test fixture" description="A fixed-step clock that refuses a drifting communication point">
  <CoSimulation modelIdentifier="clock" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit><Unit name="h"><BaseUnit s="1" factor="3600"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Modelica.SIunits.Time"><Real quantity="Time" unit="s" displayUnit="h"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="last" valueReference="1" causality="output" variability="discrete" description="the last communication point"><Real declaredType="Modelica.SIunits.Time"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u_seen" valueReference="3" causality="output" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="h" valueReference="4" causality="parameter" variability="fixed" description="the fixed step"><Real declaredType="Modelica.SIunits.Time" start="0.01"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="4"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
