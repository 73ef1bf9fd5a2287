<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Probe3" instantiationToken="{5b1d0c52-7f3e-4e8a-9c61-0d2f8a4b7e93}"
  description="Feedthrough of every type the master carries, a stair counter, a step counter and an FMU-chosen end (tests of the master's FMI 3.0 import)"
  generationTool="terrafmu tests" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Probe3" canHandleVariableCommunicationStepSize="true" hasEventMode="false"
    mightReturnEarlyFromDoStep="true"/>
  <TypeDefinitions>
    <EnumerationType name="Level"><Item name="zero" value="0"/><Item name="one" value="1"/><Item name="two" value="2"/><Item name="three" value="3"/></EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="t" valueReference="1" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="u_c" valueReference="2" causality="input" variability="continuous" start="0"/>
    <Float64 name="u_d" valueReference="3" causality="input" variability="discrete" start="0"/>
    <Int32 name="i_in" valueReference="4" causality="input" variability="discrete" start="0"/>
    <Int64 name="j_in" valueReference="5" causality="input" variability="discrete" start="0"/>
    <Enumeration name="e_in" valueReference="6" causality="input" variability="discrete" declaredType="Level" start="0"/>
    <Boolean name="b_in" valueReference="7" causality="input" variability="discrete" start="false"/>
    <String name="s_in" valueReference="8" causality="input" variability="discrete"><Start value=""/></String>
    <Float64 name="y_c" valueReference="9" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="y_d" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="i_out" valueReference="11" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="j_out" valueReference="12" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="e_out" valueReference="13" causality="output" variability="discrete" declaredType="Level" initial="calculated"/>
    <Boolean name="b_out" valueReference="14" causality="output" variability="discrete" initial="calculated"/>
    <String name="s_out" valueReference="15" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="counter" valueReference="16" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="odd" valueReference="17" causality="output" variability="discrete" initial="calculated"/>
    <String name="label" valueReference="18" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="steps" valueReference="19" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="end_time" valueReference="20" causality="parameter" variability="fixed" initial="exact" start="1e300"/>
    <Int32 name="end_mode" valueReference="21" causality="parameter" variability="fixed" initial="exact" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="9" dependencies="2"/>
    <Output valueReference="10" dependencies="3"/>
    <Output valueReference="11" dependencies="4"/>
    <Output valueReference="12" dependencies="5"/>
    <Output valueReference="13" dependencies="6"/>
    <Output valueReference="14" dependencies="7"/>
    <Output valueReference="15" dependencies="8"/>
    <Output valueReference="16"/>
    <Output valueReference="17"/>
    <Output valueReference="18"/>
    <Output valueReference="19"/>
  </ModelStructure>
</fmiModelDescription>
