<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Room" guid="{room-test}" generationTool="fsid test fixture" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="room"/>
  <UnitDefinitions><Unit name="K"><BaseUnit K="1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Modelica.SIunits.Temperature"><Real quantity="ThermodynamicTemperature" unit="K" displayUnit="degC"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="T" valueReference="0" causality="output" variability="continuous" initial="exact"><Real declaredType="Modelica.SIunits.Temperature" start="293.15"/></ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="Q" valueReference="2" causality="input" variability="continuous"><Real unit="W" start="0"/></ScalarVariable>
    <ScalarVariable name="Ta" valueReference="3" causality="parameter" variability="fixed"><Real unit="K" start="278.15"/></ScalarVariable>
    <ScalarVariable name="R" valueReference="4" causality="parameter" variability="fixed"><Real unit="K/W" start="0.01"/></ScalarVariable>
    <ScalarVariable name="C" valueReference="5" causality="parameter" variability="fixed"><Real unit="J/K" start="1e6"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
