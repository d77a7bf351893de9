<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of seat.fmu's model description. fmu-seat/build.rs reads it to generate
     the value references, names, start values and causalities the FMU uses; edit only here. -->
<fmiModelDescription fmiVersion="2.0" modelName="seat" guid="{8c4f1a52-3d6e-4f0b-9a71-2e5b6c7d8e90}"
  description="8-DOF seated driver (7-DOF human body, Patil and Palanichamy) on a 1-DOF seat suspension, vertical vibration about static equilibrium; exact discretisation of the linear model"
  author="seat-fmu developers" version="0.1.0" generationTool="seat-fmu" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="seat" needsExecutionTool="false" completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="seat" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true" maxOutputDerivativeOrder="2" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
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
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <!-- Parameter ranges (min/max): fmi2SetReal refuses a value outside them, naming the range.
       They are the ranges in which the exact discretisation stays well-conditioned for every
       step the FMU accepts (0 < h <= 0.1 s): masses 0.1..1000 kg, stiffnesses 0..1e6 N/m (the
       seat spring k_se from 100 N/m, so that the static sag stays finite), dampings
       0..1e5 N.s/m. With the lightest masses and the stiffest springs, the norm of A h stays
       below about 1e7, so the scaled matrix exponential needs a bounded number of squarings,
       and the step map composes to better than 1e-9 relative. The paper's values, and the
       optimiser's default bounds, lie well inside. -->
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="k_se" valueReference="0" causality="parameter" variability="tunable" initial="exact" description="stiffness of the seat suspension (seat mass to floor)">
      <Real unit="N/m" start="19600" min="100" max="1e6"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="c_se" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="damping of the seat suspension (seat mass to floor)">
      <Real unit="N.s/m" start="2156" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="m_se" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="mass of the seat">
      <Real unit="kg" start="15" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="m1" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="mass of the head and neck">
      <Real unit="kg" start="5.55" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="m2" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="mass of the back">
      <Real unit="kg" start="6.94" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="m3" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="mass of the upper torso">
      <Real unit="kg" start="33.33" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="m4" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="mass of the thorax">
      <Real unit="kg" start="1.389" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="m5" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="mass of the diaphragm">
      <Real unit="kg" start="0.4629" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="m6" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="mass of the abdomen">
      <Real unit="kg" start="6.02" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="m7" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="mass of the thighs and pelvis">
      <Real unit="kg" start="27.7" min="0.1" max="1000"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="k1" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="stiffness head and neck to back">
      <Real unit="N/m" start="53640" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="k2" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="stiffness back to upper torso">
      <Real unit="N/m" start="53640" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="k3" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="stiffness upper torso to thorax">
      <Real unit="N/m" start="8941" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="k4" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="stiffness thorax to diaphragm">
      <Real unit="N/m" start="8941" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="k5" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="stiffness diaphragm to abdomen">
      <Real unit="N/m" start="8941" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="k6" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="stiffness abdomen to thighs and pelvis">
      <Real unit="N/m" start="8941" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="k7" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="stiffness back to thighs and pelvis">
      <Real unit="N/m" start="53640" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="k8" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="stiffness thighs and pelvis to seat mass">
      <Real unit="N/m" start="25500" min="0" max="1e6"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="c1" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="damping head and neck to back">
      <Real unit="N.s/m" start="3651" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="c2" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="damping back to upper torso">
      <Real unit="N.s/m" start="3651" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="c3" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="damping upper torso to thorax">
      <Real unit="N.s/m" start="298" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="c4" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="damping thorax to diaphragm">
      <Real unit="N.s/m" start="298" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="c5" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="damping diaphragm to abdomen">
      <Real unit="N.s/m" start="298" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="c6" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="damping abdomen to thighs and pelvis">
      <Real unit="N.s/m" start="298" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="c7" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="damping back to thighs and pelvis">
      <Real unit="N.s/m" start="3651" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="c8" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="damping thighs and pelvis to seat mass">
      <Real unit="N.s/m" start="378" min="0" max="1e5"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="x_b" valueReference="26" causality="input" variability="continuous" description="vertical displacement of the floor (seat base), positive up; drives the seat when input_mode = 1, the floor's start when input_mode = 2">
      <Real unit="m" start="0" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="v_b" valueReference="27" causality="input" variability="continuous" description="vertical velocity of the floor (seat base), positive up; drives the seat when input_mode = 1, the floor's start when input_mode = 2">
      <Real unit="m/s" start="0" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="x_se" valueReference="28" causality="output" variability="continuous" description="vertical displacement of the seat mass from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="x1" valueReference="29" causality="output" variability="continuous" description="vertical displacement of the head and neck from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="x2" valueReference="30" causality="output" variability="continuous" description="vertical displacement of the back from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="x3" valueReference="31" causality="output" variability="continuous" description="vertical displacement of the upper torso from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="x4" valueReference="32" causality="output" variability="continuous" description="vertical displacement of the thorax from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="x5" valueReference="33" causality="output" variability="continuous" description="vertical displacement of the diaphragm from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="x6" valueReference="34" causality="output" variability="continuous" description="vertical displacement of the abdomen from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="x7" valueReference="35" causality="output" variability="continuous" description="vertical displacement of the thighs and pelvis from static equilibrium, positive up">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="v_se" valueReference="36" causality="output" variability="continuous" description="vertical velocity of the seat mass from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="29"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="v1" valueReference="37" causality="output" variability="continuous" description="vertical velocity of the head and neck from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="30"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="v2" valueReference="38" causality="output" variability="continuous" description="vertical velocity of the back from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="31"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="v3" valueReference="39" causality="output" variability="continuous" description="vertical velocity of the upper torso from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="32"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="v4" valueReference="40" causality="output" variability="continuous" description="vertical velocity of the thorax from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="33"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="v5" valueReference="41" causality="output" variability="continuous" description="vertical velocity of the diaphragm from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="34"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="v6" valueReference="42" causality="output" variability="continuous" description="vertical velocity of the abdomen from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="35"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="v7" valueReference="43" causality="output" variability="continuous" description="vertical velocity of the thighs and pelvis from static equilibrium, positive up">
      <Real unit="m/s" nominal="0.1" derivative="36"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="a_se" valueReference="44" causality="output" variability="continuous" description="vertical acceleration of the seat mass from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="37"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="a1" valueReference="45" causality="output" variability="continuous" description="vertical acceleration of the head and neck from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="38"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="a2" valueReference="46" causality="output" variability="continuous" description="vertical acceleration of the back from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="39"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="a3" valueReference="47" causality="output" variability="continuous" description="vertical acceleration of the upper torso from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="40"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="a4" valueReference="48" causality="output" variability="continuous" description="vertical acceleration of the thorax from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="41"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="a5" valueReference="49" causality="output" variability="continuous" description="vertical acceleration of the diaphragm from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="42"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="a6" valueReference="50" causality="output" variability="continuous" description="vertical acceleration of the abdomen from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="43"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="a7" valueReference="51" causality="output" variability="continuous" description="vertical acceleration of the thighs and pelvis from static equilibrium, positive up">
      <Real unit="m/s2" nominal="1" derivative="44"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="ssws" valueReference="52" causality="output" variability="continuous" description="seat suspension working space x_se - x_b (seat mass relative to floor)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="F_b" valueReference="53" causality="output" variability="continuous" description="force of the seat suspension on the floor k_se (x_se - x_b) + c_se (v_se - v_b)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="F_total" valueReference="54" causality="output" variability="continuous" description="total force of the seat on the floor, positive up, static weight included: F_b - m_susp g (at rest -m_susp g)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="m_susp" valueReference="55" causality="calculatedParameter" variability="fixed" initial="calculated" description="mass the seat suspension carries: m_se + m1 + ... + m7">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="sag" valueReference="56" causality="calculatedParameter" variability="tunable" initial="calculated" description="static deflection of the seat suspension under gravity: m_susp g / k_se (g = 9.80665 m/s2)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 58. What drives the seat (see documentation/index.html): a fixed parameter, so
         one archive serves both a master that gives the floor's motion and one that gives
         an accelerometer's signal. -->
    <ScalarVariable name="input_mode" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="what drives the seat: 1 = the floor's displacement x_b and velocity v_b; 2 = the floor's acceleration a_b (the FMU integrates the floor's x_b, v_b from it, starting from the inputs x_b, v_b)">
      <Real start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="a_b" valueReference="58" causality="input" variability="continuous" description="vertical acceleration of the floor (seat base), positive up; drives the seat when input_mode = 2, not read when input_mode = 1">
      <Real unit="m/s2" start="0" nominal="1"/>
    </ScalarVariable>
    <!-- index 60. The floor's own states (acceleration mode); continuous states in Model
         Exchange, where they stay 0 in displacement mode. -->
    <ScalarVariable name="x_floor" valueReference="59" causality="local" variability="continuous" initial="calculated" description="vertical displacement of the floor as the FMU integrates it from a_b (input_mode = 2; 0 when input_mode = 1)">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="v_floor" valueReference="60" causality="local" variability="continuous" initial="calculated" description="vertical velocity of the floor as the FMU integrates it from a_b (input_mode = 2; 0 when input_mode = 1)">
      <Real unit="m/s" nominal="0.1" derivative="60"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="a_floor" valueReference="61" causality="local" variability="continuous" initial="calculated" description="vertical acceleration of the floor that drives x_floor, v_floor: a_b when input_mode = 2, 0 when input_mode = 1">
      <Real unit="m/s2" nominal="1" derivative="61"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <!-- The knowns are the inputs and the continuous states (x, v: each a state, its
         derivative the next: v_se = der(x_se), a_se = der(v_se); the floor's x_floor,
         v_floor likewise, read when input_mode = 2). The dependencies are those of both
         modes. -->
    <Outputs>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies="27 28 29 36 37 44 60 61" dependenciesKind="tunable tunable tunable fixed tunable fixed tunable tunable"/>
      <Unknown index="46" dependencies="30 31 38 39" dependenciesKind="fixed fixed fixed fixed"/>
      <Unknown index="47" dependencies="30 31 32 36 38 39 40 44" dependenciesKind="fixed fixed fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="48" dependencies="31 32 33 39 40 41" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="49" dependencies="32 33 34 40 41 42" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="50" dependencies="33 34 35 41 42 43" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="51" dependencies="34 35 36 42 43 44" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="52" dependencies="29 31 35 36 37 39 43 44" dependenciesKind="fixed fixed fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="53" dependencies="27 29 60" dependenciesKind="constant constant constant"/>
      <Unknown index="54" dependencies="27 28 29 37 60 61" dependenciesKind="tunable tunable tunable tunable tunable tunable"/>
      <Unknown index="55" dependencies="27 28 29 37 60 61" dependenciesKind="tunable tunable tunable tunable tunable tunable"/>
    </Outputs>
    <Derivatives>
      <Unknown index="37" dependencies="37" dependenciesKind="constant"/>
      <Unknown index="38" dependencies="38" dependenciesKind="constant"/>
      <Unknown index="39" dependencies="39" dependenciesKind="constant"/>
      <Unknown index="40" dependencies="40" dependenciesKind="constant"/>
      <Unknown index="41" dependencies="41" dependenciesKind="constant"/>
      <Unknown index="42" dependencies="42" dependenciesKind="constant"/>
      <Unknown index="43" dependencies="43" dependenciesKind="constant"/>
      <Unknown index="44" dependencies="44" dependenciesKind="constant"/>
      <Unknown index="45" dependencies="27 28 29 36 37 44 60 61" dependenciesKind="tunable tunable tunable fixed tunable fixed tunable tunable"/>
      <Unknown index="46" dependencies="30 31 38 39" dependenciesKind="fixed fixed fixed fixed"/>
      <Unknown index="47" dependencies="30 31 32 36 38 39 40 44" dependenciesKind="fixed fixed fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="48" dependencies="31 32 33 39 40 41" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="49" dependencies="32 33 34 40 41 42" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="50" dependencies="33 34 35 41 42 43" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="51" dependencies="34 35 36 42 43 44" dependenciesKind="fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="52" dependencies="29 31 35 36 37 39 43 44" dependenciesKind="fixed fixed fixed fixed fixed fixed fixed fixed"/>
      <Unknown index="61" dependencies="61" dependenciesKind="constant"/>
      <Unknown index="62" dependencies="59" dependenciesKind="fixed"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56" dependencies="3 4 5 6 7 8 9 10"/>
      <Unknown index="57" dependencies="1 3 4 5 6 7 8 9 10"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
