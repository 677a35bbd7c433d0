"""Writes chain.xml, the modelDescription.xml of chain.c (200 wall nodes,
their derivatives, the two inputs): python3 make_chain_xml.py > chain.xml"""
N = 200
rows = [f'    <ScalarVariable name="T[{i + 1}]" valueReference="{i}" causality="local" variability="continuous" '
        f'initial="exact"><Real unit="degC" start="15"/></ScalarVariable>' for i in range(N)]
rows += [f'    <ScalarVariable name="der(T[{i + 1}])" valueReference="{N + i}" causality="local" '
         f'variability="continuous"><Real derivative="{i + 1}"/></ScalarVariable>' for i in range(N)]
rows += [f'    <ScalarVariable name="T_in" valueReference="{2 * N}" causality="input" variability="continuous">'
         f'<Real unit="degC" start="20"/></ScalarVariable>',
         f'    <ScalarVariable name="T_out" valueReference="{2 * N + 1}" causality="input" variability="continuous">'
         f'<Real unit="degC" start="0"/></ScalarVariable>']
derivatives = "".join(f'<Unknown index="{N + i + 1}"/>' for i in range(N))
print(f'''<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by make_chain_xml.py. -->
<fmiModelDescription fmiVersion="2.0" modelName="Chain" guid="{{chain-test}}" generationTool="fsid test fixture" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="chain"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Derivatives>{derivatives}</Derivatives>
  </ModelStructure>
</fmiModelDescription>''')
