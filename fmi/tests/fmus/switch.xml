<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Switch" guid="{switch-test}" generationTool="fsid test fixture" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="switch"/>
  <UnitDefinitions>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
    <Unit name="1"/>
    <Unit name="K/W"><BaseUnit kg="-1" m="-2" s="3" K="1"/></Unit>
    <Unit name="J/K"><BaseUnit kg="1" m="2" s="-2" K="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="7200" stepSize="600" tolerance="1e-8"/>
  <ModelVariables>
    <ScalarVariable name="T" valueReference="0" causality="output" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input" variability="continuous" description="fan speed"><Real unit="1" start="0"/></ScalarVariable>
    <ScalarVariable name="Ta" valueReference="3" causality="input" variability="continuous" description="outdoor air"><Real unit="degC" start="5"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="4" causality="local" variability="discrete"><Real/></ScalarVariable>
    <ScalarVariable name="R" valueReference="5" causality="parameter" variability="fixed"><Real unit="K/W" start="0.01"/></ScalarVariable>
    <ScalarVariable name="C" valueReference="6" causality="parameter" variability="fixed"><Real unit="J/K" start="1e6"/></ScalarVariable>
    <ScalarVariable name="P" valueReference="7" causality="parameter" variability="fixed"><Real unit="W" start="2000"/></ScalarVariable>
    <ScalarVariable name="steady" valueReference="8" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="Ta_out" valueReference="9" causality="output" variability="continuous" description="the outdoor air it was given"><Real unit="degC"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="10"/></Outputs>
    <Derivatives><Unknown index="2" dependencies="1"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="10"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
