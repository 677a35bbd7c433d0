<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Overflow" guid="{overflow-test}" generationTool="fsid test fixture" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="overflow"/>
  <ModelVariables>
    <ScalarVariable name="T" valueReference="0" causality="output" variability="continuous" initial="exact"><Real unit="degC" start="20"/></ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="t_crash" valueReference="2" causality="parameter" variability="fixed"><Real unit="s" start="100"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
