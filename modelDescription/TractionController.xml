<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="TractionController"
  guid="{3d9a7c41-52e8-4b6f-a1d3-8e0f27c5b964}"
  description="Slip regulator for one driven wheel (Ani et al. 2013 online stage): PI on the slip error with load-scaled feed-forward, gains scheduled from the plant gain dT/ds and the communication step, anti-windup, rate limit, high-sinkage escape and alarms. Sampled: doStep(t, h) acts on the inputs at t; outputs are the command for the next step."
  author="terrafmu"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="terrafmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="TractionController"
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
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Messages of calls returning fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls returning fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls returning fmi2Error (always logged)"/>
    <Category name="logStatusFatal" description="Messages of calls returning fmi2Fatal (always logged)"/>
    <Category name="logEvents" description="Phase changes, high-sinkage entries and exits, stall alarm"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="angular_velocity" valueReference="0" causality="input" variability="continuous" description="Measured wheel angular velocity omega (rad/s)">
      <Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="forward_velocity" valueReference="1" causality="input" variability="continuous" description="Measured vehicle (wheel-centre) speed v (m/s)">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="normal_load" valueReference="2" causality="input" variability="continuous" description="Measured vertical wheel load W (N); used when use_load">
      <Real unit="N" start="36.774937"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="drawbar_pull" valueReference="3" causality="input" variability="continuous" description="Measured drawbar pull DP (N), e.g. force/torque sensor; used when use_drawbar_pull">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="measured_torque" valueReference="4" causality="input" variability="continuous" description="Measured driving torque T (N.m), motor current x kt x gear ratio; used when use_measured_torque">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="enable" valueReference="5" causality="input" variability="discrete" description="Traction control active; false = coast (command ramps to 0, integrator reset)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="torque_command" valueReference="10" causality="output" variability="continuous" initial="calculated" description="Motor torque command (N.m), torque mode">
      <Real unit="N.m"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="wheel_speed_command" valueReference="11" causality="output" variability="continuous" initial="calculated" description="Wheel-speed command holding s* at the measured v (rad/s), speed mode">
      <Real unit="rad/s"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="estimated_slip" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Estimated slip s = (rs omega - v)/max(|rs omega|, |v|, deadband) (1)">
      <Real/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="slip_error" valueReference="13" causality="output" variability="continuous" initial="calculated" description="Slip error s* - s (1)">
      <Real/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="tractive_efficiency" valueReference="14" causality="output" variability="continuous" initial="calculated" description="TE = DP rs (1 - s)/T from the measurements (1); 0 when not computable">
      <Real/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="dynamic_traction_ratio" valueReference="15" causality="output" variability="continuous" initial="calculated" description="DTR = DP/W from the measurements (1); 0 when not computable">
      <Real/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="phase" valueReference="16" causality="output" variability="discrete" initial="calculated" description="Slip phase: -1 braking, 0 rising, 1 transitional, 2 high sinkage (controller thresholds)">
      <Integer/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="high_sinkage_entries" valueReference="17" causality="output" variability="discrete" initial="calculated" description="Number of entries into the high-sinkage phase">
      <Integer/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="torque_saturated" valueReference="18" causality="output" variability="discrete" initial="calculated" description="The torque command is at a torque limit">
      <Boolean/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="rate_limited" valueReference="19" causality="output" variability="discrete" initial="calculated" description="The torque command is rate limited">
      <Boolean/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="speed_saturated" valueReference="20" causality="output" variability="discrete" initial="calculated" description="The wheel-speed command is at omega_max">
      <Boolean/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="high_sinkage_alarm" valueReference="21" causality="output" variability="discrete" initial="calculated" description="In the high-sinkage phase: torque cut, supervisor should reconfigure, re-plan or wait">
      <Boolean/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="stall_alarm" valueReference="22" causality="output" variability="discrete" initial="calculated" description="Torque saturated (or escaping) with the vehicle not moving for stall_time: immobilised">
      <Boolean/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="slip_above_setpoint" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Decision: estimated slip above s*">
      <Boolean/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="pull_below_setpoint" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Decision: measured DP below the load-scaled DP*">
      <Boolean/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="efficiency_below_setpoint" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Decision: TE below TE*">
      <Boolean/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="traction_ratio_above_setpoint" valueReference="26" causality="output" variability="discrete" initial="calculated" description="Decision: DTR above DTR*">
      <Boolean/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="wheel_radius" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Wheel radius r (m)">
      <Real unit="m" displayUnit="mm" start="0.15735" min="0.001" max="10.0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="lug_height" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="Lug height h (m)">
      <Real unit="m" displayUnit="mm" start="0.01" min="0.0" max="10.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="lug_shearing_coefficient" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="Lug shearing coefficient lambda_s (1): rs = r + lambda_s h">
      <Real start="0.5" min="0.0" max="1.0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="setpoint_file" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="Setpoint file (TOML/JSON: slip, load, torque, drawbar_pull, tractive_efficiency, dynamic_traction_ratio); absolute or relative to the FMU resources; empty = use the setpoint_* parameters">
      <String start=""/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="slip_setpoint" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Slip setpoint s* (1), below high_sinkage_slip">
      <Real start="0.2" min="-1.0" max="1.0"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="setpoint_load" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Load W* of the optimum (N)">
      <Real unit="N" start="36.75" min="0.0" max="10000000.0"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="setpoint_torque" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="Torque T* at the optimum (N.m)">
      <Real unit="N.m" start="1.4" min="-100000.0" max="100000.0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="setpoint_drawbar_pull" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="Drawbar pull DP* at the optimum (N)">
      <Real unit="N" start="8.0" min="-10000000.0" max="10000000.0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="setpoint_tractive_efficiency" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="TE* at the optimum (1)">
      <Real start="0.7421714285714286" min="-10.0" max="10.0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="setpoint_dynamic_traction_ratio" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="DTR* at the optimum (1)">
      <Real start="0.21768707482993196" min="-10.0" max="10.0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="kp" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="Proportional gain (N.m per unit slip)">
      <Real unit="N.m" start="4.0" min="0.0" max="1000000.0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="ki" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="Integral gain (N.m per unit slip per s)">
      <Real unit="N.m/s" start="40.0" min="0.0" max="10000000.0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="feedforward" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="Feed-forward T*·W/W* (load-scaled optimal torque)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="torque_min" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="Lower torque limit (N.m); negative allows braking torque">
      <Real unit="N.m" start="0.0" min="-100000.0" max="100000.0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="torque_max" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="Upper torque limit (N.m)">
      <Real unit="N.m" start="6.0" min="0.0" max="100000.0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="torque_rate_limit" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="Torque rate limit (N.m/s)">
      <Real unit="N.m/s" start="40.0" min="1e-09" max="1000000000.0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="omega_max" valueReference="116" causality="parameter" variability="fixed" initial="exact" description="Limit of the wheel-speed command (rad/s)">
      <Real unit="rad/s" start="10.0" min="1e-06" max="100000.0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="low_speed_deadband" valueReference="117" causality="parameter" variability="fixed" initial="exact" description="Speed below which the slip estimate is regularised (m/s)">
      <Real unit="m/s" start="0.02" min="1e-06" max="10.0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="rising_end_slip" valueReference="118" causality="parameter" variability="fixed" initial="exact" description="Slip where the rising phase ends (1)">
      <Real start="0.2" min="0.0" max="1.0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="high_sinkage_slip" valueReference="119" causality="parameter" variability="fixed" initial="exact" description="Slip where the high-sinkage phase begins (1)">
      <Real start="0.6" min="0.0" max="1.0"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="escape_torque_fraction" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="Torque kept on escape from high sinkage, fraction of the feed-forward (1)">
      <Real start="0.5" min="0.0" max="1.0"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="stall_time" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="Time saturated and not moving before the stall alarm (s)">
      <Real unit="s" start="2.0" min="0.0" max="1000000.0"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="stall_speed" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="Speed below which the vehicle counts as not moving (m/s)">
      <Real unit="m/s" start="0.005" min="0.0" max="10.0"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="use_load" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="normal_load is measured (else the feed-forward uses T*)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="use_drawbar_pull" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="drawbar_pull is measured (TE, DTR, decisions)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="use_measured_torque" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="measured_torque is measured (else TE uses the command)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="setpoint_torque_slip_gradient" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="Plant gain G* = dT/ds at the optimum and setpoint_load (N.m per unit slip): the gain schedule's reference; 0 = unknown (the fixed kp, ki apply)">
      <Real unit="N.m" start="5.0" min="0.0" max="1000000.0"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="gain_scheduling" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="Schedule Kp = proportional_ratio*G and Ki = min(loop_bandwidth, 0.1/h)*G from the plant gain G = G*·W/W* and the communication step h (false: the fixed kp, ki)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="loop_bandwidth" valueReference="128" causality="parameter" variability="fixed" initial="exact" description="Crossover of the slip loop under gain scheduling (rad/s), capped at 0.1/h">
      <Real unit="rad/s" start="5.0" min="0.001" max="1000.0"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="proportional_ratio" valueReference="129" causality="parameter" variability="fixed" initial="exact" description="Kp/G under gain scheduling (-)">
      <Real start="0.3" min="0.0" max="0.5"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="measured_slip" valueReference="6" causality="input" variability="continuous" description="Measured slip s (1), e.g. the wheel unit's slip output or a slip estimator; used when use_measured_slip">
      <Real start="0.0"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="use_measured_slip" valueReference="130" causality="parameter" variability="fixed" initial="exact" description="measured_slip is the slip (else the controller estimates it from angular_velocity and forward_velocity)">
      <Boolean start="false"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="wheel_inertia" valueReference="131" causality="parameter" variability="fixed" initial="exact" description="Spin inertia J of the driven wheel (kg.m2): with the slip estimated from angular_velocity and forward_velocity, the slip is regulated only above 2*h*G*rs/J (below it a one-step delayed spin-soil coupling chatters); 0 = always">
      <Real unit="kg.m2" start="0.1" min="0.0" max="10000.0"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="setpoint_slip_input" valueReference="30" causality="input" variability="continuous" description="Slip setpoint s* (1) when use_setpoint_inputs, e.g. TerrainEstimator's setpoint_slip; below high_sinkage_slip">
      <Real start="0.2"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="setpoint_load_input" valueReference="31" causality="input" variability="continuous" description="Load W* of the optimum (N) when use_setpoint_inputs; [0, 1e7]">
      <Real unit="N" start="36.75"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="setpoint_torque_input" valueReference="32" causality="input" variability="continuous" description="Torque T* at the optimum (N.m) when use_setpoint_inputs; [-1e5, 1e5]">
      <Real unit="N.m" start="1.4"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="setpoint_drawbar_pull_input" valueReference="33" causality="input" variability="continuous" description="Drawbar pull DP* at the optimum (N) when use_setpoint_inputs; [-1e7, 1e7]">
      <Real unit="N" start="8.0"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="setpoint_tractive_efficiency_input" valueReference="34" causality="input" variability="continuous" description="TE* at the optimum (1) when use_setpoint_inputs; [-10, 10]">
      <Real start="0.7421714285714286"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="setpoint_dynamic_traction_ratio_input" valueReference="35" causality="input" variability="continuous" description="DTR* at the optimum (1) when use_setpoint_inputs; [-10, 10]">
      <Real start="0.21768707482993196"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="setpoint_torque_slip_gradient_input" valueReference="36" causality="input" variability="continuous" description="Plant gain G* = dT/ds at the optimum and W* (N.m per unit slip) when use_setpoint_inputs; [0, 1e6], 0 = unknown">
      <Real unit="N.m" start="5.0"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="use_setpoint_inputs" valueReference="132" causality="parameter" variability="fixed" initial="exact" description="Read the setpoint from the setpoint_*_input inputs at every step, e.g. connected to a TerrainEstimator's setpoint_* outputs; setpoint_file must then be empty (false: the setpoint_* parameters or setpoint_file)">
      <Boolean start="false"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
