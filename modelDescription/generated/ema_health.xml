<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ema_health" guid="{21e15257-b0ae-a945-a000-070f19b2211c}" description="Online health monitor of the electromechanical actuator: correlation coefficients of EMA against monitor over a sliding window, precursor lines of the motor speed, fault estimates with intervals from the fault maps in resources/, and a health state" author="EMA prognostics project" version="0.1.0" copyright="Copyright 2026 the EMA prognostics project contributors" license="MIT OR Apache-2.0" generationTool="EMA prognostics 0.1.0 (model-description, fmi2-cs)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ema_health" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="HealthState" description="Health state of the actuator from the fault estimates">
      <Enumeration>
        <Item name="unknown" value="0" description="no valid estimate yet"/>
        <Item name="nominal" value="1" description="no fault&apos;s interval at or above its degraded threshold, and the maps explain the signals"/>
        <Item name="degraded" value="2" description="a fault&apos;s interval (its lower end) at or above its degraded threshold, none at its fault threshold; or signals the maps cannot explain (consistency below the maps&apos; threshold)"/>
        <Item name="fault" value="3" description="a fault&apos;s interval (its lower end) at or above its fault threshold"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="HealthCommand" description="The periodic command the actuator flies, whose maps the estimate reads (values as command.builtin)">
      <Enumeration>
        <Item name="none" value="0" description="no command named: C and lines only, no fault estimate"/>
        <Item name="sine" value="1" description="sine 0.001 rad, 20 Hz from 0.01 s, closed loop, duration 0.21 s"/>
        <Item name="ramp" value="2" description="ramp of 10 rad/s from 0.01 s, closed loop, duration 0.4 s"/>
        <Item name="ol_step" value="3" description="step of 0.005 rad at 0.01 s, open loop (the configuration of control.closed_loop = false), duration 0.2 s"/>
        <Item name="cl_step" value="4" description="step of 0.05 rad at 0.01 s, closed loop, duration 0.2 s"/>
        <Item name="slow_ramp" value="5" description="ramp of 0.0002 rad/s from 0.01 s, closed loop, duration 0.5 s"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: illegal calls, invalid arguments, rejected values"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures (a caught panic)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Trace of the fmi2 calls (debug)"/>
    <Category name="logModel" description="Model events: initialization, reset, state restore (debug)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.5" stepSize="0.0001"/>
  <ModelVariables>
    <!-- Index 1 -->
    <ScalarVariable name="command.position" valueReference="1" description="Position command the actuator flies (checked against health.command when health.command_wired)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="ema.user.position" valueReference="10" description="The EMA&apos;s output user.position" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="ema.user.velocity" valueReference="11" description="The EMA&apos;s output user.velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="ema.motor.position" valueReference="12" description="The EMA&apos;s output motor.position" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="ema.motor.velocity" valueReference="13" description="The EMA&apos;s output motor.velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="ema.motor.torque" valueReference="14" description="The EMA&apos;s output motor.torque" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="ema.control.current_reference" valueReference="15" description="The EMA&apos;s output control.current_reference" causality="input" variability="continuous">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="monitor.user.position" valueReference="20" description="The monitor&apos;s output user.position" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="monitor.user.velocity" valueReference="21" description="The monitor&apos;s output user.velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="monitor.motor.position" valueReference="22" description="The monitor&apos;s output motor.position" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="monitor.motor.velocity" valueReference="23" description="The monitor&apos;s output motor.velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="monitor.motor.torque" valueReference="24" description="The monitor&apos;s output motor.torque" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="monitor.control.current_reference" valueReference="25" description="The monitor&apos;s output control.current_reference" causality="input" variability="continuous">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="correlation.user.position" valueReference="30" description="C of eq. 2 of user.position (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 15 -->
    <ScalarVariable name="correlation.user.velocity" valueReference="31" description="C of eq. 2 of user.velocity (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 16 -->
    <ScalarVariable name="correlation.motor.position" valueReference="32" description="C of eq. 2 of motor.position (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 17 -->
    <ScalarVariable name="correlation.motor.velocity" valueReference="33" description="C of eq. 2 of motor.velocity (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 18 -->
    <ScalarVariable name="correlation.motor.torque" valueReference="34" description="C of eq. 2 of motor.torque (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 19 -->
    <ScalarVariable name="correlation.control.current_reference" valueReference="35" description="C of eq. 2 of control.current_reference (EMA against monitor) over the sliding window; 0 while undefined" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 20 -->
    <ScalarVariable name="line.fm.frequency" valueReference="40" description="f_M = 2 p n f_wM from the window&apos;s mean motor speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- Index 21 -->
    <ScalarVariable name="line.fm.amplitude" valueReference="41" description="Amplitude of the line f_M (commutation) of the EMA&apos;s motor velocity over the window (Goertzel, Hann)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- Index 22 -->
    <ScalarVariable name="line.fm3.amplitude" valueReference="42" description="Amplitude of the line f_M/3 (coil short) of the EMA&apos;s motor velocity over the window (Goertzel, Hann)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- Index 23 -->
    <ScalarVariable name="line.fm6.amplitude" valueReference="43" description="Amplitude of the line f_M/6 (eccentricity) of the EMA&apos;s motor velocity over the window (Goertzel, Hann)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- Index 24 -->
    <ScalarVariable name="estimate.friction_factor.value" valueReference="50" description="Fault estimate of friction_factor: value of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 25 -->
    <ScalarVariable name="estimate.friction_factor.low" valueReference="51" description="Fault estimate of friction_factor: low of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 26 -->
    <ScalarVariable name="estimate.friction_factor.high" valueReference="52" description="Fault estimate of friction_factor: high of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 27 -->
    <ScalarVariable name="estimate.coil_short.value" valueReference="53" description="Fault estimate of coil_short: value of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 28 -->
    <ScalarVariable name="estimate.coil_short.low" valueReference="54" description="Fault estimate of coil_short: low of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 29 -->
    <ScalarVariable name="estimate.coil_short.high" valueReference="55" description="Fault estimate of coil_short: high of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 30 -->
    <ScalarVariable name="estimate.eccentricity.value" valueReference="56" description="Fault estimate of eccentricity: value of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 31 -->
    <ScalarVariable name="estimate.eccentricity.low" valueReference="57" description="Fault estimate of eccentricity: low of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 32 -->
    <ScalarVariable name="estimate.eccentricity.high" valueReference="58" description="Fault estimate of eccentricity: high of the last valid estimate (0 before the first)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 33 -->
    <ScalarVariable name="estimate.consistency" valueReference="59" description="Consistency figure P(chi^2 &gt;= chi^2_min) of the last valid estimate: small when the maps cannot explain it" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- Index 34 -->
    <ScalarVariable name="correlation.valid" valueReference="60" description="The window is full and every C is defined" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- Index 35 -->
    <ScalarVariable name="line.valid" valueReference="61" description="The lines were read at a steady motor speed on a full, uniformly sampled window" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- Index 36 -->
    <ScalarVariable name="estimate.valid" valueReference="62" description="The estimate outputs are from the current window: the command is the maps&apos;, the window full, uniform, of the maps&apos; length and sampling, past their settling time" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- Index 37 -->
    <ScalarVariable name="health.state" valueReference="63" description="Health state of the last valid estimate" causality="output" variability="discrete" initial="calculated">
      <Enumeration declaredType="HealthState"/>
    </ScalarVariable>
    <!-- Index 38 -->
    <ScalarVariable name="estimate.count" valueReference="64" description="Number of estimates made so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- Index 39 -->
    <ScalarVariable name="health.window" valueReference="100" description="Length of the sliding window; it holds round(window / step) + 1 samples of the first communication step; the estimate needs the maps&apos; window (a whole number of the command&apos;s periods)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" max="10.0" start="0.1"/>
    </ScalarVariable>
    <!-- Index 40 -->
    <ScalarVariable name="health.update_period" valueReference="101" description="Time between two updates of the lines and the fault estimate (C is updated every step)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0001" max="100.0" start="0.5"/>
    </ScalarVariable>
    <!-- Index 41 -->
    <ScalarVariable name="health.command" valueReference="102" description="The periodic command the actuator flies; the maps in resources/ must be for it. none: no estimate" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="HealthCommand" start="1"/>
    </ScalarVariable>
    <!-- Index 42 -->
    <ScalarVariable name="health.command_wired" valueReference="103" description="true: command.position is wired, and an estimate also needs it to follow health.command over the window (to 1e-6 of the command&apos;s amplitude); false: the host&apos;s word is taken (e.g. the EMA runs command.builtin)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- Index 43 -->
    <ScalarVariable name="motor.pole_pairs" valueReference="104" description="Pole pairs p of the motor, for f_M = 2 p n f_wM (n = 3 phases)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="16" start="4"/>
    </ScalarVariable>
    <!-- Index 44 -->
    <ScalarVariable name="health.friction_factor.degraded" valueReference="110" description="Threshold of friction_factor: an interval whose lower end is at or above it is degraded" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="10.0" start="2.0"/>
    </ScalarVariable>
    <!-- Index 45 -->
    <ScalarVariable name="health.friction_factor.fault" valueReference="111" description="Threshold of friction_factor: an interval whose lower end is at or above it is fault" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="10.0" start="4.0"/>
    </ScalarVariable>
    <!-- Index 46 -->
    <ScalarVariable name="health.coil_short.degraded" valueReference="112" description="Threshold of coil_short: an interval whose lower end is at or above it is degraded" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="0.3" start="0.02"/>
    </ScalarVariable>
    <!-- Index 47 -->
    <ScalarVariable name="health.coil_short.fault" valueReference="113" description="Threshold of coil_short: an interval whose lower end is at or above it is fault" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="0.3" start="0.05"/>
    </ScalarVariable>
    <!-- Index 48 -->
    <ScalarVariable name="health.eccentricity.degraded" valueReference="114" description="Threshold of eccentricity: an interval whose lower end is at or above it is degraded" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="0.3" start="0.02"/>
    </ScalarVariable>
    <!-- Index 49 -->
    <ScalarVariable name="health.eccentricity.fault" valueReference="115" description="Threshold of eccentricity: an interval whose lower end is at or above it is fault" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.0" max="0.3" start="0.05"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
      <Unknown index="25" dependencies="" dependenciesKind=""/>
      <Unknown index="26" dependencies="" dependenciesKind=""/>
      <Unknown index="27" dependencies="" dependenciesKind=""/>
      <Unknown index="28" dependencies="" dependenciesKind=""/>
      <Unknown index="29" dependencies="" dependenciesKind=""/>
      <Unknown index="30" dependencies="" dependenciesKind=""/>
      <Unknown index="31" dependencies="" dependenciesKind=""/>
      <Unknown index="32" dependencies="" dependenciesKind=""/>
      <Unknown index="33" dependencies="" dependenciesKind=""/>
      <Unknown index="34" dependencies="" dependenciesKind=""/>
      <Unknown index="35" dependencies="" dependenciesKind=""/>
      <Unknown index="36" dependencies="" dependenciesKind=""/>
      <Unknown index="37" dependencies="" dependenciesKind=""/>
      <Unknown index="38" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
      <Unknown index="25" dependencies="" dependenciesKind=""/>
      <Unknown index="26" dependencies="" dependenciesKind=""/>
      <Unknown index="27" dependencies="" dependenciesKind=""/>
      <Unknown index="28" dependencies="" dependenciesKind=""/>
      <Unknown index="29" dependencies="" dependenciesKind=""/>
      <Unknown index="30" dependencies="" dependenciesKind=""/>
      <Unknown index="31" dependencies="" dependenciesKind=""/>
      <Unknown index="32" dependencies="" dependenciesKind=""/>
      <Unknown index="33" dependencies="" dependenciesKind=""/>
      <Unknown index="34" dependencies="" dependenciesKind=""/>
      <Unknown index="35" dependencies="" dependenciesKind=""/>
      <Unknown index="36" dependencies="" dependenciesKind=""/>
      <Unknown index="37" dependencies="" dependenciesKind=""/>
      <Unknown index="38" dependencies="" dependenciesKind=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
