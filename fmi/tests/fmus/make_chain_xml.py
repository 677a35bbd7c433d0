"""Writes chain.xml, the modelDescription.xml of chain.c (200 wall nodes,
their derivatives with their dependencies, the two inputs):
python3 make_chain_xml.py > chain.xml"""
N = 200
rows = [f'    <ScalarVariable name="T[{i + 1}]" valueReference="{i}" causality="local" variability="continuous" '
        f'initial="exact"><Real unit="degC" start="15"/></ScalarVariable>' for i in range(N)]
rows += [f'    <ScalarVariable name="der(T[{i + 1}])" valueReference="{N + i}" causality="local" '
         f'variability="continuous"><Real derivative="{i + 1}"/></ScalarVariable>' for i in range(N)]
rows += [f'    <ScalarVariable name="T_in" valueReference="{2 * N}" causality="input" variability="continuous">'
         f'<Real unit="degC" start="20"/></ScalarVariable>',
         f'    <ScalarVariable name="T_out" valueReference="{2 * N + 1}" causality="input" variability="continuous">'
         f'<Real unit="degC" start="0"/></ScalarVariable>']
def dependencies(i):
    """The nodes beside node i (1-based variable indices), T_in for the first, T_out for the last."""
    near = [j + 1 for j in (i - 1, i, i + 1) if 0 <= j < N]
    inputs = ([2 * N + 1] if i == 0 else []) + ([2 * N + 2] if i == N - 1 else [])
    return " ".join(map(str, near + inputs))
derivatives = "".join(f'<Unknown index="{N + i + 1}" dependencies="{dependencies(i)}"/>' for i in range(N))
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
