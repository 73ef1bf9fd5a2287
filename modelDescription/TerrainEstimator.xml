<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="TerrainEstimator"
  guid="{8b2f4e61-0c7a-4d39-9e15-6a3c5d7f1b28}"
  description="Online estimation for one driven wheel (docs/online.md): slip by fusion of encoder, IMU and ground speed (Kalman filter), the soil under the wheel identified from torque, pull and sinkage (EKF on the closed form, with soil-change detection), and the controller's setpoint re-solved on the identified soil. Sampled: doStep(t, h) reads each sensor channel due at t at its configured rate; outputs are the estimates after the step."
  author="terrafmu"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="terrafmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="TerrainEstimator"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="TerrainEstimator.Objective" description="What the adaptive optimum maximises or meets">
      <Enumeration>
        <Item name="max_tractive_efficiency" value="0" description="The slip of maximum tractive efficiency in [0.02, max_slip]"/>
        <Item name="required_traction_ratio" value="1" description="The least slip in [0.02, max_slip] whose DTR reaches required_dynamic_traction_ratio"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Messages of calls returning fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls returning fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls returning fmi2Error (always logged)"/>
    <Category name="logStatusFatal" description="Messages of calls returning fmi2Fatal (always logged)"/>
    <Category name="logEvents" description="Detected soil changes, end of re-learning, adopted setpoints"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="angular_velocity" valueReference="0" causality="input" variability="continuous" description="Measured wheel angular velocity omega (rad/s), the wheel encoder; read at the encoder rate">
      <Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="measured_torque" valueReference="1" causality="input" variability="continuous" description="Measured wheel torque T (N.m), e.g. from the motor current; read at the motor-current rate">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="specific_force" valueReference="2" causality="input" variability="continuous" description="IMU specific force along the chassis a + g sin(pitch) (m/s2); read at the accelerometer rate">
      <Real unit="m/s2" start="0.0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="pitch" valueReference="3" causality="input" variability="continuous" description="IMU pitch, nose up positive (rad); read at the pitch rate">
      <Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="ground_speed" valueReference="4" causality="input" variability="continuous" description="Chassis speed over ground (m/s), visual odometry or a fifth wheel; read at its rate, never when the sensor configuration has no ground_speed">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="sinkage" valueReference="5" causality="input" variability="continuous" description="Measured sinkage z (m); read at its rate, never when the sensor configuration has no sinkage">
      <Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="drawbar_pull" valueReference="6" causality="input" variability="continuous" description="Measured drawbar pull DP (N) at the wheel mount; read at its rate, never when the sensor configuration has no drawbar_pull">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="normal_load" valueReference="7" causality="input" variability="continuous" description="Wheel normal load W (N), at which the soil model is evaluated; read every step; 0 = no identification on that step; negative discards the step">
      <Real unit="N" start="36.75"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="estimated_slip" valueReference="10" causality="output" variability="continuous" initial="calculated" description="Estimated slip s (1) of the slip filter">
      <Real/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="estimated_slip_std" valueReference="11" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_slip (1)">
      <Real/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="estimated_speed" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Estimated chassis speed v (m/s)">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="estimated_speed_std" valueReference="13" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_speed (m/s)">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="estimated_cohesion" valueReference="14" causality="output" variability="continuous" initial="calculated" description="Identified cohesion c (Pa)">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="estimated_cohesion_std" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_cohesion (Pa)">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="estimated_friction_angle" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Identified internal friction angle phi (rad)">
      <Real unit="rad"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="estimated_friction_angle_std" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_friction_angle (rad)">
      <Real unit="rad"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="estimated_shear_deformation_modulus" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Identified shear deformation modulus K (m)">
      <Real unit="m"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="estimated_shear_deformation_modulus_std" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_shear_deformation_modulus (m)">
      <Real unit="m"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="estimated_sinkage_modulus" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Identified pressure-sinkage coefficient Ks (Pa/m^N) with a sinkage sensor; the prior's without (std 0)">
      <Real/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="estimated_sinkage_modulus_std" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_sinkage_modulus (Pa/m^N); 0 when not identified">
      <Real/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="estimated_sinkage_exponent" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Identified sinkage exponent N (1) with a sinkage sensor; the prior's without (std 0)">
      <Real/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="estimated_sinkage_exponent_std" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Standard deviation of estimated_sinkage_exponent (1); 0 when not identified">
      <Real/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="change_statistic" valueReference="24" causality="output" variability="continuous" initial="calculated" description="CUSUM statistic g of the soil-change detector (1)">
      <Real/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="soil_changes_detected" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Number of soil changes detected">
      <Integer/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="relearning" valueReference="26" causality="output" variability="discrete" initial="calculated" description="The identification is re-learning after a detected change (the setpoint is not adapted meanwhile)">
      <Boolean/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="setpoint_slip" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Held slip setpoint s* (1); connect to TractionController's setpoint_slip_input">
      <Real/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="setpoint_load" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Held load W* of the optimum (N); connect to setpoint_load_input">
      <Real unit="N"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="setpoint_torque" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Held torque T* (N.m); connect to setpoint_torque_input">
      <Real unit="N.m"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="setpoint_drawbar_pull" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Held drawbar pull DP* (N); connect to setpoint_drawbar_pull_input">
      <Real unit="N"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="setpoint_tractive_efficiency" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Held TE* (1); connect to setpoint_tractive_efficiency_input">
      <Real/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="setpoint_dynamic_traction_ratio" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Held DTR* (1); connect to setpoint_dynamic_traction_ratio_input">
      <Real/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="setpoint_torque_slip_gradient" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Held plant gain G* = dT/ds at the optimum (N.m per unit slip); connect to setpoint_torque_slip_gradient_input">
      <Real unit="N.m"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="wheel_radius" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Wheel radius r to the rim (m)">
      <Real unit="m" displayUnit="mm" start="0.15735" min="0.001" max="10"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="wheel_width" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="Wheel width b (m)">
      <Real unit="m" displayUnit="mm" start="0.165" min="0.001" max="10"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="lug_height" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="Lug (grouser) height h (m), at most the radius">
      <Real unit="m" displayUnit="mm" start="0.01" min="0" max="10"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="lug_count" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="Number of lugs (documentation only; the closed form does not use it)">
      <Integer start="24" min="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="lug_shearing_coefficient" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Lug shearing coefficient lambda_s (1): rs = r + lambda_s h">
      <Real start="0.5" min="0" max="1"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="soil" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Prior soil, a name from resources/soils.toml: where the identification starts, and the coefficients it does not identify">
      <String start="lete-sand"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="sensors_file" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="Sensor configuration (TOML, docs/online.md section 1): rates, noise and which optional sensors are fitted; absolute or relative to the FMU resources; empty = the default suite">
      <String start=""/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="nominal_load" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="Load W* (N) at which the optimum is solved">
      <Real unit="N" start="36.75" min="0.001" max="10000000"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="objective" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="What the optimum is: the slip of maximum TE up to max_slip, or the least slip whose DTR reaches required_dynamic_traction_ratio">
      <Enumeration declaredType="TerrainEstimator.Objective" start="0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="max_slip" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="Largest slip the optimum may have (1)">
      <Real start="0.4" min="0.03" max="0.95"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="required_dynamic_traction_ratio" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="DTR the required_traction_ratio objective asks for (1)">
      <Real start="0.2" min="-10" max="10"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="initial_setpoint_file" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="The setpoint held from the start (TOML/JSON setpoint file as TractionController's setpoint_file, fields it omits from the prior soil's optimum); absolute or relative to the FMU resources; empty = the prior soil's optimum">
      <String start=""/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="adapt" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="Follow the identified soil's optimum (false: hold the initial setpoint; the soil is still identified)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="terrain_interval" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="Interval of the soil identification (s), on the samples that arrived in it">
      <Real unit="s" start="0.01" min="1e-05" max="10"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="wheel_inertia" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="Spin inertia J of the wheel with motor and gearbox reflected to it (kg.m2): the soil torque is measured_torque less J domega/dt and wheel_damping*omega; 0, 0 = measured_torque is the soil torque">
      <Real unit="kg.m2" start="0" min="0" max="10000"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="wheel_damping" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="Viscous bearing and gearbox loss (N.m.s/rad), taken off measured_torque with wheel_inertia">
      <Real unit="N.m.s/rad" start="0" min="0" max="10000"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
