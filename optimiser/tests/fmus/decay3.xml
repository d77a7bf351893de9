<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="decay3" instantiationToken="{9a8c2f64-3b1d-4e7a-8c55-0d6b2e4f7a19}"
  variableNamingConvention="flat">
  <CoSimulation modelIdentifier="decay3" canHandleVariableCommunicationStepSize="true"
    providesIntermediateUpdate="false" hasEventMode="false"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="der_x" valueReference="2" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="tunable" start="1" unit="1/s"/>
    <Float64 name="x0" valueReference="4" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="u" valueReference="5" causality="input" variability="continuous" start="0"/>
    <Float64 name="stop_at" valueReference="6" causality="parameter" variability="fixed" start="1e300" unit="s"/>
    <Float64 name="fail_at" valueReference="7" causality="parameter" variability="fixed" start="1e300" unit="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies="5"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
