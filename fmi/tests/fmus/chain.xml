<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by make_chain_xml.py. -->
<fmiModelDescription fmiVersion="2.0" modelName="Chain" guid="{chain-test}" generationTool="fsid test fixture" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="chain"/>
  <ModelVariables>
    <ScalarVariable name="T[1]" valueReference="0" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[2]" valueReference="1" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[3]" valueReference="2" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[4]" valueReference="3" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[5]" valueReference="4" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[6]" valueReference="5" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[7]" valueReference="6" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[8]" valueReference="7" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[9]" valueReference="8" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[10]" valueReference="9" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[11]" valueReference="10" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[12]" valueReference="11" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[13]" valueReference="12" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[14]" valueReference="13" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[15]" valueReference="14" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[16]" valueReference="15" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[17]" valueReference="16" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[18]" valueReference="17" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[19]" valueReference="18" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[20]" valueReference="19" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[21]" valueReference="20" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[22]" valueReference="21" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[23]" valueReference="22" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[24]" valueReference="23" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[25]" valueReference="24" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[26]" valueReference="25" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[27]" valueReference="26" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[28]" valueReference="27" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[29]" valueReference="28" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[30]" valueReference="29" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[31]" valueReference="30" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[32]" valueReference="31" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[33]" valueReference="32" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[34]" valueReference="33" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[35]" valueReference="34" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[36]" valueReference="35" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[37]" valueReference="36" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[38]" valueReference="37" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[39]" valueReference="38" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[40]" valueReference="39" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[41]" valueReference="40" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[42]" valueReference="41" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[43]" valueReference="42" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[44]" valueReference="43" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[45]" valueReference="44" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[46]" valueReference="45" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[47]" valueReference="46" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[48]" valueReference="47" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[49]" valueReference="48" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[50]" valueReference="49" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[51]" valueReference="50" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[52]" valueReference="51" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[53]" valueReference="52" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[54]" valueReference="53" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[55]" valueReference="54" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[56]" valueReference="55" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[57]" valueReference="56" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[58]" valueReference="57" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[59]" valueReference="58" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[60]" valueReference="59" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[61]" valueReference="60" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[62]" valueReference="61" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[63]" valueReference="62" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[64]" valueReference="63" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[65]" valueReference="64" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[66]" valueReference="65" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[67]" valueReference="66" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[68]" valueReference="67" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[69]" valueReference="68" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[70]" valueReference="69" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[71]" valueReference="70" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[72]" valueReference="71" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[73]" valueReference="72" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[74]" valueReference="73" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[75]" valueReference="74" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[76]" valueReference="75" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[77]" valueReference="76" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[78]" valueReference="77" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[79]" valueReference="78" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[80]" valueReference="79" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[81]" valueReference="80" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[82]" valueReference="81" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[83]" valueReference="82" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[84]" valueReference="83" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[85]" valueReference="84" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[86]" valueReference="85" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[87]" valueReference="86" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[88]" valueReference="87" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[89]" valueReference="88" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[90]" valueReference="89" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[91]" valueReference="90" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[92]" valueReference="91" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[93]" valueReference="92" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[94]" valueReference="93" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[95]" valueReference="94" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[96]" valueReference="95" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[97]" valueReference="96" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[98]" valueReference="97" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[99]" valueReference="98" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[100]" valueReference="99" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[101]" valueReference="100" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[102]" valueReference="101" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[103]" valueReference="102" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[104]" valueReference="103" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[105]" valueReference="104" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[106]" valueReference="105" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[107]" valueReference="106" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[108]" valueReference="107" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[109]" valueReference="108" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[110]" valueReference="109" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[111]" valueReference="110" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[112]" valueReference="111" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[113]" valueReference="112" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[114]" valueReference="113" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[115]" valueReference="114" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[116]" valueReference="115" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[117]" valueReference="116" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[118]" valueReference="117" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[119]" valueReference="118" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[120]" valueReference="119" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[121]" valueReference="120" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[122]" valueReference="121" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[123]" valueReference="122" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[124]" valueReference="123" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[125]" valueReference="124" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[126]" valueReference="125" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[127]" valueReference="126" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[128]" valueReference="127" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[129]" valueReference="128" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[130]" valueReference="129" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[131]" valueReference="130" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[132]" valueReference="131" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[133]" valueReference="132" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[134]" valueReference="133" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[135]" valueReference="134" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[136]" valueReference="135" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[137]" valueReference="136" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[138]" valueReference="137" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[139]" valueReference="138" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[140]" valueReference="139" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[141]" valueReference="140" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[142]" valueReference="141" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[143]" valueReference="142" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[144]" valueReference="143" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[145]" valueReference="144" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[146]" valueReference="145" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[147]" valueReference="146" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[148]" valueReference="147" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[149]" valueReference="148" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[150]" valueReference="149" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[151]" valueReference="150" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[152]" valueReference="151" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[153]" valueReference="152" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[154]" valueReference="153" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[155]" valueReference="154" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[156]" valueReference="155" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[157]" valueReference="156" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[158]" valueReference="157" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[159]" valueReference="158" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[160]" valueReference="159" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[161]" valueReference="160" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[162]" valueReference="161" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[163]" valueReference="162" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[164]" valueReference="163" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[165]" valueReference="164" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[166]" valueReference="165" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[167]" valueReference="166" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[168]" valueReference="167" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[169]" valueReference="168" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[170]" valueReference="169" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[171]" valueReference="170" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[172]" valueReference="171" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[173]" valueReference="172" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[174]" valueReference="173" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[175]" valueReference="174" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[176]" valueReference="175" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[177]" valueReference="176" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[178]" valueReference="177" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[179]" valueReference="178" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[180]" valueReference="179" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[181]" valueReference="180" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[182]" valueReference="181" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[183]" valueReference="182" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[184]" valueReference="183" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[185]" valueReference="184" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[186]" valueReference="185" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[187]" valueReference="186" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[188]" valueReference="187" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[189]" valueReference="188" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[190]" valueReference="189" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[191]" valueReference="190" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[192]" valueReference="191" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[193]" valueReference="192" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[194]" valueReference="193" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[195]" valueReference="194" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[196]" valueReference="195" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[197]" valueReference="196" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[198]" valueReference="197" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[199]" valueReference="198" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="T[200]" valueReference="199" causality="local" variability="continuous" initial="exact"><Real unit="degC" start="15"/></ScalarVariable>
    <ScalarVariable name="der(T[1])" valueReference="200" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="der(T[2])" valueReference="201" causality="local" variability="continuous"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="der(T[3])" valueReference="202" causality="local" variability="continuous"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="der(T[4])" valueReference="203" causality="local" variability="continuous"><Real derivative="4"/></ScalarVariable>
    <ScalarVariable name="der(T[5])" valueReference="204" causality="local" variability="continuous"><Real derivative="5"/></ScalarVariable>
    <ScalarVariable name="der(T[6])" valueReference="205" causality="local" variability="continuous"><Real derivative="6"/></ScalarVariable>
    <ScalarVariable name="der(T[7])" valueReference="206" causality="local" variability="continuous"><Real derivative="7"/></ScalarVariable>
    <ScalarVariable name="der(T[8])" valueReference="207" causality="local" variability="continuous"><Real derivative="8"/></ScalarVariable>
    <ScalarVariable name="der(T[9])" valueReference="208" causality="local" variability="continuous"><Real derivative="9"/></ScalarVariable>
    <ScalarVariable name="der(T[10])" valueReference="209" causality="local" variability="continuous"><Real derivative="10"/></ScalarVariable>
    <ScalarVariable name="der(T[11])" valueReference="210" causality="local" variability="continuous"><Real derivative="11"/></ScalarVariable>
    <ScalarVariable name="der(T[12])" valueReference="211" causality="local" variability="continuous"><Real derivative="12"/></ScalarVariable>
    <ScalarVariable name="der(T[13])" valueReference="212" causality="local" variability="continuous"><Real derivative="13"/></ScalarVariable>
    <ScalarVariable name="der(T[14])" valueReference="213" causality="local" variability="continuous"><Real derivative="14"/></ScalarVariable>
    <ScalarVariable name="der(T[15])" valueReference="214" causality="local" variability="continuous"><Real derivative="15"/></ScalarVariable>
    <ScalarVariable name="der(T[16])" valueReference="215" causality="local" variability="continuous"><Real derivative="16"/></ScalarVariable>
    <ScalarVariable name="der(T[17])" valueReference="216" causality="local" variability="continuous"><Real derivative="17"/></ScalarVariable>
    <ScalarVariable name="der(T[18])" valueReference="217" causality="local" variability="continuous"><Real derivative="18"/></ScalarVariable>
    <ScalarVariable name="der(T[19])" valueReference="218" causality="local" variability="continuous"><Real derivative="19"/></ScalarVariable>
    <ScalarVariable name="der(T[20])" valueReference="219" causality="local" variability="continuous"><Real derivative="20"/></ScalarVariable>
    <ScalarVariable name="der(T[21])" valueReference="220" causality="local" variability="continuous"><Real derivative="21"/></ScalarVariable>
    <ScalarVariable name="der(T[22])" valueReference="221" causality="local" variability="continuous"><Real derivative="22"/></ScalarVariable>
    <ScalarVariable name="der(T[23])" valueReference="222" causality="local" variability="continuous"><Real derivative="23"/></ScalarVariable>
    <ScalarVariable name="der(T[24])" valueReference="223" causality="local" variability="continuous"><Real derivative="24"/></ScalarVariable>
    <ScalarVariable name="der(T[25])" valueReference="224" causality="local" variability="continuous"><Real derivative="25"/></ScalarVariable>
    <ScalarVariable name="der(T[26])" valueReference="225" causality="local" variability="continuous"><Real derivative="26"/></ScalarVariable>
    <ScalarVariable name="der(T[27])" valueReference="226" causality="local" variability="continuous"><Real derivative="27"/></ScalarVariable>
    <ScalarVariable name="der(T[28])" valueReference="227" causality="local" variability="continuous"><Real derivative="28"/></ScalarVariable>
    <ScalarVariable name="der(T[29])" valueReference="228" causality="local" variability="continuous"><Real derivative="29"/></ScalarVariable>
    <ScalarVariable name="der(T[30])" valueReference="229" causality="local" variability="continuous"><Real derivative="30"/></ScalarVariable>
    <ScalarVariable name="der(T[31])" valueReference="230" causality="local" variability="continuous"><Real derivative="31"/></ScalarVariable>
    <ScalarVariable name="der(T[32])" valueReference="231" causality="local" variability="continuous"><Real derivative="32"/></ScalarVariable>
    <ScalarVariable name="der(T[33])" valueReference="232" causality="local" variability="continuous"><Real derivative="33"/></ScalarVariable>
    <ScalarVariable name="der(T[34])" valueReference="233" causality="local" variability="continuous"><Real derivative="34"/></ScalarVariable>
    <ScalarVariable name="der(T[35])" valueReference="234" causality="local" variability="continuous"><Real derivative="35"/></ScalarVariable>
    <ScalarVariable name="der(T[36])" valueReference="235" causality="local" variability="continuous"><Real derivative="36"/></ScalarVariable>
    <ScalarVariable name="der(T[37])" valueReference="236" causality="local" variability="continuous"><Real derivative="37"/></ScalarVariable>
    <ScalarVariable name="der(T[38])" valueReference="237" causality="local" variability="continuous"><Real derivative="38"/></ScalarVariable>
    <ScalarVariable name="der(T[39])" valueReference="238" causality="local" variability="continuous"><Real derivative="39"/></ScalarVariable>
    <ScalarVariable name="der(T[40])" valueReference="239" causality="local" variability="continuous"><Real derivative="40"/></ScalarVariable>
    <ScalarVariable name="der(T[41])" valueReference="240" causality="local" variability="continuous"><Real derivative="41"/></ScalarVariable>
    <ScalarVariable name="der(T[42])" valueReference="241" causality="local" variability="continuous"><Real derivative="42"/></ScalarVariable>
    <ScalarVariable name="der(T[43])" valueReference="242" causality="local" variability="continuous"><Real derivative="43"/></ScalarVariable>
    <ScalarVariable name="der(T[44])" valueReference="243" causality="local" variability="continuous"><Real derivative="44"/></ScalarVariable>
    <ScalarVariable name="der(T[45])" valueReference="244" causality="local" variability="continuous"><Real derivative="45"/></ScalarVariable>
    <ScalarVariable name="der(T[46])" valueReference="245" causality="local" variability="continuous"><Real derivative="46"/></ScalarVariable>
    <ScalarVariable name="der(T[47])" valueReference="246" causality="local" variability="continuous"><Real derivative="47"/></ScalarVariable>
    <ScalarVariable name="der(T[48])" valueReference="247" causality="local" variability="continuous"><Real derivative="48"/></ScalarVariable>
    <ScalarVariable name="der(T[49])" valueReference="248" causality="local" variability="continuous"><Real derivative="49"/></ScalarVariable>
    <ScalarVariable name="der(T[50])" valueReference="249" causality="local" variability="continuous"><Real derivative="50"/></ScalarVariable>
    <ScalarVariable name="der(T[51])" valueReference="250" causality="local" variability="continuous"><Real derivative="51"/></ScalarVariable>
    <ScalarVariable name="der(T[52])" valueReference="251" causality="local" variability="continuous"><Real derivative="52"/></ScalarVariable>
    <ScalarVariable name="der(T[53])" valueReference="252" causality="local" variability="continuous"><Real derivative="53"/></ScalarVariable>
    <ScalarVariable name="der(T[54])" valueReference="253" causality="local" variability="continuous"><Real derivative="54"/></ScalarVariable>
    <ScalarVariable name="der(T[55])" valueReference="254" causality="local" variability="continuous"><Real derivative="55"/></ScalarVariable>
    <ScalarVariable name="der(T[56])" valueReference="255" causality="local" variability="continuous"><Real derivative="56"/></ScalarVariable>
    <ScalarVariable name="der(T[57])" valueReference="256" causality="local" variability="continuous"><Real derivative="57"/></ScalarVariable>
    <ScalarVariable name="der(T[58])" valueReference="257" causality="local" variability="continuous"><Real derivative="58"/></ScalarVariable>
    <ScalarVariable name="der(T[59])" valueReference="258" causality="local" variability="continuous"><Real derivative="59"/></ScalarVariable>
    <ScalarVariable name="der(T[60])" valueReference="259" causality="local" variability="continuous"><Real derivative="60"/></ScalarVariable>
    <ScalarVariable name="der(T[61])" valueReference="260" causality="local" variability="continuous"><Real derivative="61"/></ScalarVariable>
    <ScalarVariable name="der(T[62])" valueReference="261" causality="local" variability="continuous"><Real derivative="62"/></ScalarVariable>
    <ScalarVariable name="der(T[63])" valueReference="262" causality="local" variability="continuous"><Real derivative="63"/></ScalarVariable>
    <ScalarVariable name="der(T[64])" valueReference="263" causality="local" variability="continuous"><Real derivative="64"/></ScalarVariable>
    <ScalarVariable name="der(T[65])" valueReference="264" causality="local" variability="continuous"><Real derivative="65"/></ScalarVariable>
    <ScalarVariable name="der(T[66])" valueReference="265" causality="local" variability="continuous"><Real derivative="66"/></ScalarVariable>
    <ScalarVariable name="der(T[67])" valueReference="266" causality="local" variability="continuous"><Real derivative="67"/></ScalarVariable>
    <ScalarVariable name="der(T[68])" valueReference="267" causality="local" variability="continuous"><Real derivative="68"/></ScalarVariable>
    <ScalarVariable name="der(T[69])" valueReference="268" causality="local" variability="continuous"><Real derivative="69"/></ScalarVariable>
    <ScalarVariable name="der(T[70])" valueReference="269" causality="local" variability="continuous"><Real derivative="70"/></ScalarVariable>
    <ScalarVariable name="der(T[71])" valueReference="270" causality="local" variability="continuous"><Real derivative="71"/></ScalarVariable>
    <ScalarVariable name="der(T[72])" valueReference="271" causality="local" variability="continuous"><Real derivative="72"/></ScalarVariable>
    <ScalarVariable name="der(T[73])" valueReference="272" causality="local" variability="continuous"><Real derivative="73"/></ScalarVariable>
    <ScalarVariable name="der(T[74])" valueReference="273" causality="local" variability="continuous"><Real derivative="74"/></ScalarVariable>
    <ScalarVariable name="der(T[75])" valueReference="274" causality="local" variability="continuous"><Real derivative="75"/></ScalarVariable>
    <ScalarVariable name="der(T[76])" valueReference="275" causality="local" variability="continuous"><Real derivative="76"/></ScalarVariable>
    <ScalarVariable name="der(T[77])" valueReference="276" causality="local" variability="continuous"><Real derivative="77"/></ScalarVariable>
    <ScalarVariable name="der(T[78])" valueReference="277" causality="local" variability="continuous"><Real derivative="78"/></ScalarVariable>
    <ScalarVariable name="der(T[79])" valueReference="278" causality="local" variability="continuous"><Real derivative="79"/></ScalarVariable>
    <ScalarVariable name="der(T[80])" valueReference="279" causality="local" variability="continuous"><Real derivative="80"/></ScalarVariable>
    <ScalarVariable name="der(T[81])" valueReference="280" causality="local" variability="continuous"><Real derivative="81"/></ScalarVariable>
    <ScalarVariable name="der(T[82])" valueReference="281" causality="local" variability="continuous"><Real derivative="82"/></ScalarVariable>
    <ScalarVariable name="der(T[83])" valueReference="282" causality="local" variability="continuous"><Real derivative="83"/></ScalarVariable>
    <ScalarVariable name="der(T[84])" valueReference="283" causality="local" variability="continuous"><Real derivative="84"/></ScalarVariable>
    <ScalarVariable name="der(T[85])" valueReference="284" causality="local" variability="continuous"><Real derivative="85"/></ScalarVariable>
    <ScalarVariable name="der(T[86])" valueReference="285" causality="local" variability="continuous"><Real derivative="86"/></ScalarVariable>
    <ScalarVariable name="der(T[87])" valueReference="286" causality="local" variability="continuous"><Real derivative="87"/></ScalarVariable>
    <ScalarVariable name="der(T[88])" valueReference="287" causality="local" variability="continuous"><Real derivative="88"/></ScalarVariable>
    <ScalarVariable name="der(T[89])" valueReference="288" causality="local" variability="continuous"><Real derivative="89"/></ScalarVariable>
    <ScalarVariable name="der(T[90])" valueReference="289" causality="local" variability="continuous"><Real derivative="90"/></ScalarVariable>
    <ScalarVariable name="der(T[91])" valueReference="290" causality="local" variability="continuous"><Real derivative="91"/></ScalarVariable>
    <ScalarVariable name="der(T[92])" valueReference="291" causality="local" variability="continuous"><Real derivative="92"/></ScalarVariable>
    <ScalarVariable name="der(T[93])" valueReference="292" causality="local" variability="continuous"><Real derivative="93"/></ScalarVariable>
    <ScalarVariable name="der(T[94])" valueReference="293" causality="local" variability="continuous"><Real derivative="94"/></ScalarVariable>
    <ScalarVariable name="der(T[95])" valueReference="294" causality="local" variability="continuous"><Real derivative="95"/></ScalarVariable>
    <ScalarVariable name="der(T[96])" valueReference="295" causality="local" variability="continuous"><Real derivative="96"/></ScalarVariable>
    <ScalarVariable name="der(T[97])" valueReference="296" causality="local" variability="continuous"><Real derivative="97"/></ScalarVariable>
    <ScalarVariable name="der(T[98])" valueReference="297" causality="local" variability="continuous"><Real derivative="98"/></ScalarVariable>
    <ScalarVariable name="der(T[99])" valueReference="298" causality="local" variability="continuous"><Real derivative="99"/></ScalarVariable>
    <ScalarVariable name="der(T[100])" valueReference="299" causality="local" variability="continuous"><Real derivative="100"/></ScalarVariable>
    <ScalarVariable name="der(T[101])" valueReference="300" causality="local" variability="continuous"><Real derivative="101"/></ScalarVariable>
    <ScalarVariable name="der(T[102])" valueReference="301" causality="local" variability="continuous"><Real derivative="102"/></ScalarVariable>
    <ScalarVariable name="der(T[103])" valueReference="302" causality="local" variability="continuous"><Real derivative="103"/></ScalarVariable>
    <ScalarVariable name="der(T[104])" valueReference="303" causality="local" variability="continuous"><Real derivative="104"/></ScalarVariable>
    <ScalarVariable name="der(T[105])" valueReference="304" causality="local" variability="continuous"><Real derivative="105"/></ScalarVariable>
    <ScalarVariable name="der(T[106])" valueReference="305" causality="local" variability="continuous"><Real derivative="106"/></ScalarVariable>
    <ScalarVariable name="der(T[107])" valueReference="306" causality="local" variability="continuous"><Real derivative="107"/></ScalarVariable>
    <ScalarVariable name="der(T[108])" valueReference="307" causality="local" variability="continuous"><Real derivative="108"/></ScalarVariable>
    <ScalarVariable name="der(T[109])" valueReference="308" causality="local" variability="continuous"><Real derivative="109"/></ScalarVariable>
    <ScalarVariable name="der(T[110])" valueReference="309" causality="local" variability="continuous"><Real derivative="110"/></ScalarVariable>
    <ScalarVariable name="der(T[111])" valueReference="310" causality="local" variability="continuous"><Real derivative="111"/></ScalarVariable>
    <ScalarVariable name="der(T[112])" valueReference="311" causality="local" variability="continuous"><Real derivative="112"/></ScalarVariable>
    <ScalarVariable name="der(T[113])" valueReference="312" causality="local" variability="continuous"><Real derivative="113"/></ScalarVariable>
    <ScalarVariable name="der(T[114])" valueReference="313" causality="local" variability="continuous"><Real derivative="114"/></ScalarVariable>
    <ScalarVariable name="der(T[115])" valueReference="314" causality="local" variability="continuous"><Real derivative="115"/></ScalarVariable>
    <ScalarVariable name="der(T[116])" valueReference="315" causality="local" variability="continuous"><Real derivative="116"/></ScalarVariable>
    <ScalarVariable name="der(T[117])" valueReference="316" causality="local" variability="continuous"><Real derivative="117"/></ScalarVariable>
    <ScalarVariable name="der(T[118])" valueReference="317" causality="local" variability="continuous"><Real derivative="118"/></ScalarVariable>
    <ScalarVariable name="der(T[119])" valueReference="318" causality="local" variability="continuous"><Real derivative="119"/></ScalarVariable>
    <ScalarVariable name="der(T[120])" valueReference="319" causality="local" variability="continuous"><Real derivative="120"/></ScalarVariable>
    <ScalarVariable name="der(T[121])" valueReference="320" causality="local" variability="continuous"><Real derivative="121"/></ScalarVariable>
    <ScalarVariable name="der(T[122])" valueReference="321" causality="local" variability="continuous"><Real derivative="122"/></ScalarVariable>
    <ScalarVariable name="der(T[123])" valueReference="322" causality="local" variability="continuous"><Real derivative="123"/></ScalarVariable>
    <ScalarVariable name="der(T[124])" valueReference="323" causality="local" variability="continuous"><Real derivative="124"/></ScalarVariable>
    <ScalarVariable name="der(T[125])" valueReference="324" causality="local" variability="continuous"><Real derivative="125"/></ScalarVariable>
    <ScalarVariable name="der(T[126])" valueReference="325" causality="local" variability="continuous"><Real derivative="126"/></ScalarVariable>
    <ScalarVariable name="der(T[127])" valueReference="326" causality="local" variability="continuous"><Real derivative="127"/></ScalarVariable>
    <ScalarVariable name="der(T[128])" valueReference="327" causality="local" variability="continuous"><Real derivative="128"/></ScalarVariable>
    <ScalarVariable name="der(T[129])" valueReference="328" causality="local" variability="continuous"><Real derivative="129"/></ScalarVariable>
    <ScalarVariable name="der(T[130])" valueReference="329" causality="local" variability="continuous"><Real derivative="130"/></ScalarVariable>
    <ScalarVariable name="der(T[131])" valueReference="330" causality="local" variability="continuous"><Real derivative="131"/></ScalarVariable>
    <ScalarVariable name="der(T[132])" valueReference="331" causality="local" variability="continuous"><Real derivative="132"/></ScalarVariable>
    <ScalarVariable name="der(T[133])" valueReference="332" causality="local" variability="continuous"><Real derivative="133"/></ScalarVariable>
    <ScalarVariable name="der(T[134])" valueReference="333" causality="local" variability="continuous"><Real derivative="134"/></ScalarVariable>
    <ScalarVariable name="der(T[135])" valueReference="334" causality="local" variability="continuous"><Real derivative="135"/></ScalarVariable>
    <ScalarVariable name="der(T[136])" valueReference="335" causality="local" variability="continuous"><Real derivative="136"/></ScalarVariable>
    <ScalarVariable name="der(T[137])" valueReference="336" causality="local" variability="continuous"><Real derivative="137"/></ScalarVariable>
    <ScalarVariable name="der(T[138])" valueReference="337" causality="local" variability="continuous"><Real derivative="138"/></ScalarVariable>
    <ScalarVariable name="der(T[139])" valueReference="338" causality="local" variability="continuous"><Real derivative="139"/></ScalarVariable>
    <ScalarVariable name="der(T[140])" valueReference="339" causality="local" variability="continuous"><Real derivative="140"/></ScalarVariable>
    <ScalarVariable name="der(T[141])" valueReference="340" causality="local" variability="continuous"><Real derivative="141"/></ScalarVariable>
    <ScalarVariable name="der(T[142])" valueReference="341" causality="local" variability="continuous"><Real derivative="142"/></ScalarVariable>
    <ScalarVariable name="der(T[143])" valueReference="342" causality="local" variability="continuous"><Real derivative="143"/></ScalarVariable>
    <ScalarVariable name="der(T[144])" valueReference="343" causality="local" variability="continuous"><Real derivative="144"/></ScalarVariable>
    <ScalarVariable name="der(T[145])" valueReference="344" causality="local" variability="continuous"><Real derivative="145"/></ScalarVariable>
    <ScalarVariable name="der(T[146])" valueReference="345" causality="local" variability="continuous"><Real derivative="146"/></ScalarVariable>
    <ScalarVariable name="der(T[147])" valueReference="346" causality="local" variability="continuous"><Real derivative="147"/></ScalarVariable>
    <ScalarVariable name="der(T[148])" valueReference="347" causality="local" variability="continuous"><Real derivative="148"/></ScalarVariable>
    <ScalarVariable name="der(T[149])" valueReference="348" causality="local" variability="continuous"><Real derivative="149"/></ScalarVariable>
    <ScalarVariable name="der(T[150])" valueReference="349" causality="local" variability="continuous"><Real derivative="150"/></ScalarVariable>
    <ScalarVariable name="der(T[151])" valueReference="350" causality="local" variability="continuous"><Real derivative="151"/></ScalarVariable>
    <ScalarVariable name="der(T[152])" valueReference="351" causality="local" variability="continuous"><Real derivative="152"/></ScalarVariable>
    <ScalarVariable name="der(T[153])" valueReference="352" causality="local" variability="continuous"><Real derivative="153"/></ScalarVariable>
    <ScalarVariable name="der(T[154])" valueReference="353" causality="local" variability="continuous"><Real derivative="154"/></ScalarVariable>
    <ScalarVariable name="der(T[155])" valueReference="354" causality="local" variability="continuous"><Real derivative="155"/></ScalarVariable>
    <ScalarVariable name="der(T[156])" valueReference="355" causality="local" variability="continuous"><Real derivative="156"/></ScalarVariable>
    <ScalarVariable name="der(T[157])" valueReference="356" causality="local" variability="continuous"><Real derivative="157"/></ScalarVariable>
    <ScalarVariable name="der(T[158])" valueReference="357" causality="local" variability="continuous"><Real derivative="158"/></ScalarVariable>
    <ScalarVariable name="der(T[159])" valueReference="358" causality="local" variability="continuous"><Real derivative="159"/></ScalarVariable>
    <ScalarVariable name="der(T[160])" valueReference="359" causality="local" variability="continuous"><Real derivative="160"/></ScalarVariable>
    <ScalarVariable name="der(T[161])" valueReference="360" causality="local" variability="continuous"><Real derivative="161"/></ScalarVariable>
    <ScalarVariable name="der(T[162])" valueReference="361" causality="local" variability="continuous"><Real derivative="162"/></ScalarVariable>
    <ScalarVariable name="der(T[163])" valueReference="362" causality="local" variability="continuous"><Real derivative="163"/></ScalarVariable>
    <ScalarVariable name="der(T[164])" valueReference="363" causality="local" variability="continuous"><Real derivative="164"/></ScalarVariable>
    <ScalarVariable name="der(T[165])" valueReference="364" causality="local" variability="continuous"><Real derivative="165"/></ScalarVariable>
    <ScalarVariable name="der(T[166])" valueReference="365" causality="local" variability="continuous"><Real derivative="166"/></ScalarVariable>
    <ScalarVariable name="der(T[167])" valueReference="366" causality="local" variability="continuous"><Real derivative="167"/></ScalarVariable>
    <ScalarVariable name="der(T[168])" valueReference="367" causality="local" variability="continuous"><Real derivative="168"/></ScalarVariable>
    <ScalarVariable name="der(T[169])" valueReference="368" causality="local" variability="continuous"><Real derivative="169"/></ScalarVariable>
    <ScalarVariable name="der(T[170])" valueReference="369" causality="local" variability="continuous"><Real derivative="170"/></ScalarVariable>
    <ScalarVariable name="der(T[171])" valueReference="370" causality="local" variability="continuous"><Real derivative="171"/></ScalarVariable>
    <ScalarVariable name="der(T[172])" valueReference="371" causality="local" variability="continuous"><Real derivative="172"/></ScalarVariable>
    <ScalarVariable name="der(T[173])" valueReference="372" causality="local" variability="continuous"><Real derivative="173"/></ScalarVariable>
    <ScalarVariable name="der(T[174])" valueReference="373" causality="local" variability="continuous"><Real derivative="174"/></ScalarVariable>
    <ScalarVariable name="der(T[175])" valueReference="374" causality="local" variability="continuous"><Real derivative="175"/></ScalarVariable>
    <ScalarVariable name="der(T[176])" valueReference="375" causality="local" variability="continuous"><Real derivative="176"/></ScalarVariable>
    <ScalarVariable name="der(T[177])" valueReference="376" causality="local" variability="continuous"><Real derivative="177"/></ScalarVariable>
    <ScalarVariable name="der(T[178])" valueReference="377" causality="local" variability="continuous"><Real derivative="178"/></ScalarVariable>
    <ScalarVariable name="der(T[179])" valueReference="378" causality="local" variability="continuous"><Real derivative="179"/></ScalarVariable>
    <ScalarVariable name="der(T[180])" valueReference="379" causality="local" variability="continuous"><Real derivative="180"/></ScalarVariable>
    <ScalarVariable name="der(T[181])" valueReference="380" causality="local" variability="continuous"><Real derivative="181"/></ScalarVariable>
    <ScalarVariable name="der(T[182])" valueReference="381" causality="local" variability="continuous"><Real derivative="182"/></ScalarVariable>
    <ScalarVariable name="der(T[183])" valueReference="382" causality="local" variability="continuous"><Real derivative="183"/></ScalarVariable>
    <ScalarVariable name="der(T[184])" valueReference="383" causality="local" variability="continuous"><Real derivative="184"/></ScalarVariable>
    <ScalarVariable name="der(T[185])" valueReference="384" causality="local" variability="continuous"><Real derivative="185"/></ScalarVariable>
    <ScalarVariable name="der(T[186])" valueReference="385" causality="local" variability="continuous"><Real derivative="186"/></ScalarVariable>
    <ScalarVariable name="der(T[187])" valueReference="386" causality="local" variability="continuous"><Real derivative="187"/></ScalarVariable>
    <ScalarVariable name="der(T[188])" valueReference="387" causality="local" variability="continuous"><Real derivative="188"/></ScalarVariable>
    <ScalarVariable name="der(T[189])" valueReference="388" causality="local" variability="continuous"><Real derivative="189"/></ScalarVariable>
    <ScalarVariable name="der(T[190])" valueReference="389" causality="local" variability="continuous"><Real derivative="190"/></ScalarVariable>
    <ScalarVariable name="der(T[191])" valueReference="390" causality="local" variability="continuous"><Real derivative="191"/></ScalarVariable>
    <ScalarVariable name="der(T[192])" valueReference="391" causality="local" variability="continuous"><Real derivative="192"/></ScalarVariable>
    <ScalarVariable name="der(T[193])" valueReference="392" causality="local" variability="continuous"><Real derivative="193"/></ScalarVariable>
    <ScalarVariable name="der(T[194])" valueReference="393" causality="local" variability="continuous"><Real derivative="194"/></ScalarVariable>
    <ScalarVariable name="der(T[195])" valueReference="394" causality="local" variability="continuous"><Real derivative="195"/></ScalarVariable>
    <ScalarVariable name="der(T[196])" valueReference="395" causality="local" variability="continuous"><Real derivative="196"/></ScalarVariable>
    <ScalarVariable name="der(T[197])" valueReference="396" causality="local" variability="continuous"><Real derivative="197"/></ScalarVariable>
    <ScalarVariable name="der(T[198])" valueReference="397" causality="local" variability="continuous"><Real derivative="198"/></ScalarVariable>
    <ScalarVariable name="der(T[199])" valueReference="398" causality="local" variability="continuous"><Real derivative="199"/></ScalarVariable>
    <ScalarVariable name="der(T[200])" valueReference="399" causality="local" variability="continuous"><Real derivative="200"/></ScalarVariable>
    <ScalarVariable name="T_in" valueReference="400" causality="input" variability="continuous"><Real unit="degC" start="20"/></ScalarVariable>
    <ScalarVariable name="T_out" valueReference="401" causality="input" variability="continuous"><Real unit="degC" start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Derivatives><Unknown index="201" dependencies="1 2 401"/><Unknown index="202" dependencies="1 2 3"/><Unknown index="203" dependencies="2 3 4"/><Unknown index="204" dependencies="3 4 5"/><Unknown index="205" dependencies="4 5 6"/><Unknown index="206" dependencies="5 6 7"/><Unknown index="207" dependencies="6 7 8"/><Unknown index="208" dependencies="7 8 9"/><Unknown index="209" dependencies="8 9 10"/><Unknown index="210" dependencies="9 10 11"/><Unknown index="211" dependencies="10 11 12"/><Unknown index="212" dependencies="11 12 13"/><Unknown index="213" dependencies="12 13 14"/><Unknown index="214" dependencies="13 14 15"/><Unknown index="215" dependencies="14 15 16"/><Unknown index="216" dependencies="15 16 17"/><Unknown index="217" dependencies="16 17 18"/><Unknown index="218" dependencies="17 18 19"/><Unknown index="219" dependencies="18 19 20"/><Unknown index="220" dependencies="19 20 21"/><Unknown index="221" dependencies="20 21 22"/><Unknown index="222" dependencies="21 22 23"/><Unknown index="223" dependencies="22 23 24"/><Unknown index="224" dependencies="23 24 25"/><Unknown index="225" dependencies="24 25 26"/><Unknown index="226" dependencies="25 26 27"/><Unknown index="227" dependencies="26 27 28"/><Unknown index="228" dependencies="27 28 29"/><Unknown index="229" dependencies="28 29 30"/><Unknown index="230" dependencies="29 30 31"/><Unknown index="231" dependencies="30 31 32"/><Unknown index="232" dependencies="31 32 33"/><Unknown index="233" dependencies="32 33 34"/><Unknown index="234" dependencies="33 34 35"/><Unknown index="235" dependencies="34 35 36"/><Unknown index="236" dependencies="35 36 37"/><Unknown index="237" dependencies="36 37 38"/><Unknown index="238" dependencies="37 38 39"/><Unknown index="239" dependencies="38 39 40"/><Unknown index="240" dependencies="39 40 41"/><Unknown index="241" dependencies="40 41 42"/><Unknown index="242" dependencies="41 42 43"/><Unknown index="243" dependencies="42 43 44"/><Unknown index="244" dependencies="43 44 45"/><Unknown index="245" dependencies="44 45 46"/><Unknown index="246" dependencies="45 46 47"/><Unknown index="247" dependencies="46 47 48"/><Unknown index="248" dependencies="47 48 49"/><Unknown index="249" dependencies="48 49 50"/><Unknown index="250" dependencies="49 50 51"/><Unknown index="251" dependencies="50 51 52"/><Unknown index="252" dependencies="51 52 53"/><Unknown index="253" dependencies="52 53 54"/><Unknown index="254" dependencies="53 54 55"/><Unknown index="255" dependencies="54 55 56"/><Unknown index="256" dependencies="55 56 57"/><Unknown index="257" dependencies="56 57 58"/><Unknown index="258" dependencies="57 58 59"/><Unknown index="259" dependencies="58 59 60"/><Unknown index="260" dependencies="59 60 61"/><Unknown index="261" dependencies="60 61 62"/><Unknown index="262" dependencies="61 62 63"/><Unknown index="263" dependencies="62 63 64"/><Unknown index="264" dependencies="63 64 65"/><Unknown index="265" dependencies="64 65 66"/><Unknown index="266" dependencies="65 66 67"/><Unknown index="267" dependencies="66 67 68"/><Unknown index="268" dependencies="67 68 69"/><Unknown index="269" dependencies="68 69 70"/><Unknown index="270" dependencies="69 70 71"/><Unknown index="271" dependencies="70 71 72"/><Unknown index="272" dependencies="71 72 73"/><Unknown index="273" dependencies="72 73 74"/><Unknown index="274" dependencies="73 74 75"/><Unknown index="275" dependencies="74 75 76"/><Unknown index="276" dependencies="75 76 77"/><Unknown index="277" dependencies="76 77 78"/><Unknown index="278" dependencies="77 78 79"/><Unknown index="279" dependencies="78 79 80"/><Unknown index="280" dependencies="79 80 81"/><Unknown index="281" dependencies="80 81 82"/><Unknown index="282" dependencies="81 82 83"/><Unknown index="283" dependencies="82 83 84"/><Unknown index="284" dependencies="83 84 85"/><Unknown index="285" dependencies="84 85 86"/><Unknown index="286" dependencies="85 86 87"/><Unknown index="287" dependencies="86 87 88"/><Unknown index="288" dependencies="87 88 89"/><Unknown index="289" dependencies="88 89 90"/><Unknown index="290" dependencies="89 90 91"/><Unknown index="291" dependencies="90 91 92"/><Unknown index="292" dependencies="91 92 93"/><Unknown index="293" dependencies="92 93 94"/><Unknown index="294" dependencies="93 94 95"/><Unknown index="295" dependencies="94 95 96"/><Unknown index="296" dependencies="95 96 97"/><Unknown index="297" dependencies="96 97 98"/><Unknown index="298" dependencies="97 98 99"/><Unknown index="299" dependencies="98 99 100"/><Unknown index="300" dependencies="99 100 101"/><Unknown index="301" dependencies="100 101 102"/><Unknown index="302" dependencies="101 102 103"/><Unknown index="303" dependencies="102 103 104"/><Unknown index="304" dependencies="103 104 105"/><Unknown index="305" dependencies="104 105 106"/><Unknown index="306" dependencies="105 106 107"/><Unknown index="307" dependencies="106 107 108"/><Unknown index="308" dependencies="107 108 109"/><Unknown index="309" dependencies="108 109 110"/><Unknown index="310" dependencies="109 110 111"/><Unknown index="311" dependencies="110 111 112"/><Unknown index="312" dependencies="111 112 113"/><Unknown index="313" dependencies="112 113 114"/><Unknown index="314" dependencies="113 114 115"/><Unknown index="315" dependencies="114 115 116"/><Unknown index="316" dependencies="115 116 117"/><Unknown index="317" dependencies="116 117 118"/><Unknown index="318" dependencies="117 118 119"/><Unknown index="319" dependencies="118 119 120"/><Unknown index="320" dependencies="119 120 121"/><Unknown index="321" dependencies="120 121 122"/><Unknown index="322" dependencies="121 122 123"/><Unknown index="323" dependencies="122 123 124"/><Unknown index="324" dependencies="123 124 125"/><Unknown index="325" dependencies="124 125 126"/><Unknown index="326" dependencies="125 126 127"/><Unknown index="327" dependencies="126 127 128"/><Unknown index="328" dependencies="127 128 129"/><Unknown index="329" dependencies="128 129 130"/><Unknown index="330" dependencies="129 130 131"/><Unknown index="331" dependencies="130 131 132"/><Unknown index="332" dependencies="131 132 133"/><Unknown index="333" dependencies="132 133 134"/><Unknown index="334" dependencies="133 134 135"/><Unknown index="335" dependencies="134 135 136"/><Unknown index="336" dependencies="135 136 137"/><Unknown index="337" dependencies="136 137 138"/><Unknown index="338" dependencies="137 138 139"/><Unknown index="339" dependencies="138 139 140"/><Unknown index="340" dependencies="139 140 141"/><Unknown index="341" dependencies="140 141 142"/><Unknown index="342" dependencies="141 142 143"/><Unknown index="343" dependencies="142 143 144"/><Unknown index="344" dependencies="143 144 145"/><Unknown index="345" dependencies="144 145 146"/><Unknown index="346" dependencies="145 146 147"/><Unknown index="347" dependencies="146 147 148"/><Unknown index="348" dependencies="147 148 149"/><Unknown index="349" dependencies="148 149 150"/><Unknown index="350" dependencies="149 150 151"/><Unknown index="351" dependencies="150 151 152"/><Unknown index="352" dependencies="151 152 153"/><Unknown index="353" dependencies="152 153 154"/><Unknown index="354" dependencies="153 154 155"/><Unknown index="355" dependencies="154 155 156"/><Unknown index="356" dependencies="155 156 157"/><Unknown index="357" dependencies="156 157 158"/><Unknown index="358" dependencies="157 158 159"/><Unknown index="359" dependencies="158 159 160"/><Unknown index="360" dependencies="159 160 161"/><Unknown index="361" dependencies="160 161 162"/><Unknown index="362" dependencies="161 162 163"/><Unknown index="363" dependencies="162 163 164"/><Unknown index="364" dependencies="163 164 165"/><Unknown index="365" dependencies="164 165 166"/><Unknown index="366" dependencies="165 166 167"/><Unknown index="367" dependencies="166 167 168"/><Unknown index="368" dependencies="167 168 169"/><Unknown index="369" dependencies="168 169 170"/><Unknown index="370" dependencies="169 170 171"/><Unknown index="371" dependencies="170 171 172"/><Unknown index="372" dependencies="171 172 173"/><Unknown index="373" dependencies="172 173 174"/><Unknown index="374" dependencies="173 174 175"/><Unknown index="375" dependencies="174 175 176"/><Unknown index="376" dependencies="175 176 177"/><Unknown index="377" dependencies="176 177 178"/><Unknown index="378" dependencies="177 178 179"/><Unknown index="379" dependencies="178 179 180"/><Unknown index="380" dependencies="179 180 181"/><Unknown index="381" dependencies="180 181 182"/><Unknown index="382" dependencies="181 182 183"/><Unknown index="383" dependencies="182 183 184"/><Unknown index="384" dependencies="183 184 185"/><Unknown index="385" dependencies="184 185 186"/><Unknown index="386" dependencies="185 186 187"/><Unknown index="387" dependencies="186 187 188"/><Unknown index="388" dependencies="187 188 189"/><Unknown index="389" dependencies="188 189 190"/><Unknown index="390" dependencies="189 190 191"/><Unknown index="391" dependencies="190 191 192"/><Unknown index="392" dependencies="191 192 193"/><Unknown index="393" dependencies="192 193 194"/><Unknown index="394" dependencies="193 194 195"/><Unknown index="395" dependencies="194 195 196"/><Unknown index="396" dependencies="195 196 197"/><Unknown index="397" dependencies="196 197 198"/><Unknown index="398" dependencies="197 198 199"/><Unknown index="399" dependencies="198 199 200"/><Unknown index="400" dependencies="199 200 402"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
