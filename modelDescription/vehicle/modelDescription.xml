<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of vehicle.fmu's model description. fmu-vehicle/build.rs reads it to generate
     the value references, names, start values and ranges the FMU uses; edit only here. -->
<fmiModelDescription fmiVersion="2.0" modelName="vehicle" guid="{3b9e6d21-7c4a-4e58-b0f3-91d2a6e45c17}"
  description="Quarter car (sprung and unsprung mass, suspension spring and damper, tyre) on an ISO 8608 random road or a road input, loaded by the seat at the floor; exact discretisation of the linear model"
  author="seat-fmu developers" version="0.1.0" generationTool="seat-fmu" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="vehicle" needsExecutionTool="false" completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="vehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="errors: illegal calls, bad values (always logged)"/>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logStatusDiscard" description="discarded steps"/>
    <Category name="logCalls" description="every FMI call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <!-- Parameter ranges (min/max): fmi2SetReal refuses a value outside them, naming the range.
       Masses 1..1e5 kg (sprung) and 1..1e4 kg (unsprung), stiffnesses up to 1e7 N/m (k_s from
       100 N/m and k_t from 1000 N/m, so the static deflections stay finite), dampings up to
       1e6 N.s/m (suspension) and 1e5 N.s/m (tyre). With the lightest masses and the stiffest
       springs the norm of A h stays below about 1e7 for every step the FMU accepts
       (0 < h <= 0.1 s): the scaled matrix exponential needs a bounded number of squarings.
       road_class, road_seed and road_external must be whole numbers (the model checks). -->
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="m_s" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="sprung mass: the quarter of the body the seat is mounted on, without the seat and driver">
      <Real unit="kg" start="250" min="1" max="1e5"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="m_u" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="unsprung mass: wheel, tyre, brake and axle share">
      <Real unit="kg" start="37.5" min="1" max="1e4"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="k_s" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="stiffness of the suspension spring (sprung to unsprung mass)">
      <Real unit="N/m" start="15825" min="100" max="1e7"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="c_s" valueReference="3" causality="parameter" variability="tunable" initial="exact" description="damping of the suspension damper (sprung to unsprung mass)">
      <Real unit="N.s/m" start="1500" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="k_t" valueReference="4" causality="parameter" variability="tunable" initial="exact" description="vertical stiffness of the tyre (unsprung mass to road)">
      <Real unit="N/m" start="163250" min="1000" max="1e7"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="c_t" valueReference="5" causality="parameter" variability="tunable" initial="exact" description="vertical damping of the tyre (unsprung mass to road)">
      <Real unit="N.s/m" start="0" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="F_static" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="static force of the seat on the floor, positive up, about which the states are measured (default: the default seat and driver, -96.3919 kg g)">
      <Real unit="N" start="-945.281626135" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="road_class" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="ISO 8608 road class of the internal road: 1 A, 2 B, 3 C, 4 D, 5 E, 6 F, 7 G, 8 H; 0: Gd(n0) from road_gd0">
      <Real start="3" min="0" max="8"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="road_gd0" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="ISO 8608 displacement PSD Gd(n0) at n0 = 0.1 cycles/m, used when road_class = 0">
      <Real unit="m3" start="256e-6" min="1e-9" max="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="road_speed" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="vehicle speed over the internal road">
      <Real unit="m/s" start="20" min="0.1" max="100"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="road_seed" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="seed of the internal road's random frequencies and phases (a whole number)">
      <Real start="1" min="0" max="9007199254740991"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="road_external" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="road source: 0 the internal ISO 8608 road, 1 the input z_r_in">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="F_seat" valueReference="12" causality="input" variability="continuous" description="force of the seat on the floor at the seat mounting, positive up on the vehicle (connect the seat's F_total)">
      <Real unit="N" start="-945.281626135"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="z_r_in" valueReference="13" causality="input" variability="continuous" description="road height under the tyre, positive up, used when road_external = 1">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="x_floor" valueReference="14" causality="output" variability="continuous" description="vertical displacement of the floor at the seat mounting (the sprung mass) from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="v_floor" valueReference="15" causality="output" variability="continuous" description="vertical velocity of the floor at the seat mounting, positive up">
      <Real unit="m/s" nominal="0.1" derivative="15"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="a_floor" valueReference="16" causality="output" variability="continuous" description="vertical acceleration of the floor at the seat mounting, positive up">
      <Real unit="m/s2" nominal="1" derivative="16"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="x_u" valueReference="17" causality="output" variability="continuous" description="vertical displacement of the unsprung mass from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="v_u" valueReference="18" causality="output" variability="continuous" description="vertical velocity of the unsprung mass, positive up">
      <Real unit="m/s" nominal="0.1" derivative="18"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="z_r" valueReference="19" causality="output" variability="continuous" description="road height under the tyre, positive up (internal road or z_r_in)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="d_tyre" valueReference="20" causality="output" variability="continuous" description="dynamic tyre deflection x_u - z_r (positive: the tyre less compressed than at rest)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="F_tyre_static" valueReference="21" causality="calculatedParameter" variability="fixed" initial="calculated" description="static tyre load (m_s + m_u) g - F_static; the tyre lifts off when k_t d_tyre exceeds it">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="sag_s" valueReference="22" causality="calculatedParameter" variability="tunable" initial="calculated" description="static deflection of the suspension spring: (m_s g - F_static) / k_s">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="a_u" valueReference="23" causality="local" variability="continuous" initial="calculated" description="vertical acceleration of the unsprung mass, positive up (Model Exchange: the derivative of v_u; with road_external = 1 the road's rate is taken as 0, as an input carries no derivative)">
      <Real unit="m/s2" nominal="1" derivative="19"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <!-- The knowns are the inputs and the continuous states x_floor, x_u, v_floor, v_u (in
         that order the state vector; their derivatives v_floor, v_u, a_floor, a_u). The road
         z_r also depends on time (the internal road). -->
    <Outputs>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies="13 15 16 18 19" dependenciesKind="fixed tunable tunable tunable tunable"/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="14" dependenciesKind="constant"/>
      <Unknown index="21" dependencies="14 18" dependenciesKind="constant constant"/>
    </Outputs>
    <Derivatives>
      <Unknown index="16" dependencies="16" dependenciesKind="constant"/>
      <Unknown index="19" dependencies="19" dependenciesKind="constant"/>
      <Unknown index="17" dependencies="13 15 16 18 19" dependenciesKind="fixed tunable tunable tunable tunable"/>
      <Unknown index="24" dependencies="14 15 16 18 19" dependenciesKind="tunable tunable tunable tunable tunable"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22" dependencies="1 2 7"/>
      <Unknown index="23" dependencies="1 3 7"/>
      <Unknown index="24"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
