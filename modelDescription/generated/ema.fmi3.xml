<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ema" instantiationToken="{c850ab26-5f9c-6bc5-be1d-44e2e22afac0}" description="Electromechanical actuator of a primary flight control with progressive faults (dry friction, backlash, coil short per phase, rotor static eccentricity): BLDC motor, control electronics, reducer and surface" author="EMA prognostics project" version="0.1.0" copyright="Copyright 2026 the EMA prognostics project contributors" license="MIT OR Apache-2.0" generationTool="EMA prognostics 0.1.0 (model-description, fmi2-cs)" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ema_fmi3" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="V.s/rad">
      <BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="A.s/rad">
      <BaseUnit s="1" A="1" rad="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="BuiltinCommand" description="A built-in position command: none, or one of the standard commands of the paper">
      <Item name="none" value="0" description="no built-in command: the input command.position drives the actuator"/>
      <Item name="sine" value="1" description="sine 0.001 rad, 20 Hz from 0.01 s, closed loop, duration 0.21 s"/>
      <Item name="ramp" value="2" description="ramp of 10 rad/s from 0.01 s, closed loop, duration 0.4 s"/>
      <Item name="ol_step" value="3" description="step of 0.005 rad at 0.01 s, open loop (the configuration of control.closed_loop = false), duration 0.2 s"/>
      <Item name="cl_step" value="4" description="step of 0.05 rad at 0.01 s, closed loop, duration 0.2 s"/>
      <Item name="slow_ramp" value="5" description="ramp of 0.0002 rad/s from 0.01 s, closed loop, duration 0.5 s"/>
    </EnumerationType>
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
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="command.position" valueReference="1" description="Position command theta_c at the user (surface)" causality="input" variability="continuous" intermediateUpdate="true" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="load.torque" valueReference="2" description="Aerodynamic hinge moment on the surface; positive opposes positive motion" causality="input" variability="continuous" intermediateUpdate="true" unit="N.m" start="0.0"/>
    <Float64 name="user.position" valueReference="10" description="Surface (user) position theta_U" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="user.velocity" valueReference="11" description="Surface (user) angular velocity omega_U" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="motor.position" valueReference="12" description="Motor shaft position theta_M" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="motor.velocity" valueReference="13" description="Motor shaft angular velocity omega_M" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="motor.torque" valueReference="14" description="Electromagnetic motor torque T_M after saturation, mean over the last communication step" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="control.current_reference" valueReference="15" description="Reference current I_ref of the actuator control electronics, mean over the last communication step" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.current_a" valueReference="16" description="Phase a current I_a" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.current_b" valueReference="17" description="Phase b current I_b" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.current_c" valueReference="18" description="Phase c current I_c" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.short_current_a" valueReference="19" description="Current circulating in the shorted turns of phase a (a closed loop coupled with the phase&apos;s healthy turns; 0 without a short)" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.short_current_b" valueReference="20" description="Current circulating in the shorted turns of phase b (a closed loop coupled with the phase&apos;s healthy turns; 0 without a short)" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.short_current_c" valueReference="21" description="Current circulating in the shorted turns of phase c (a closed loop coupled with the phase&apos;s healthy turns; 0 without a short)" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="motor.short_torque" valueReference="22" description="Braking torque of the shorted loops at the motor shaft (part of motor.torque): sum of K_e s_i f_i I_short,i" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="motor.short_heat_power" valueReference="23" description="Heat released in the shorted loops, sum of (s_i R + R_c) I_short,i^2" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="motor.short_heat_energy" valueReference="24" description="Heat released in the shorted loops since the start of the run" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Boolean name="control.closed_loop" valueReference="100" description="Position loop closed (true) or the open-loop configuration with the position feedback removed (false); ignored while command.builtin selects a test command, which brings its own configuration" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Enumeration name="command.builtin" valueReference="101" description="Built-in test command for a stand-alone run with nothing connected. none (default): the input command.position drives the actuator. Any other item: that standard command of the paper replaces command.position (which is then ignored), sampled at the start of each communication step with the time counted from the experiment&apos;s start, and sets the loop configuration it is defined with (open loop for ol_step, closed otherwise; control.closed_loop is then ignored); load.torque still applies" causality="parameter" variability="fixed" initial="exact" declaredType="BuiltinCommand" start="0"/>
    <Float64 name="fault.friction_factor" valueReference="200" description="Dry friction (static and dynamic, motor and user) as a multiple of the nominal friction (1 = nominal, the paper&apos;s NC)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.0" max="10.0" start="1.0"/>
    <Float64 name="fault.backlash" valueReference="201" description="Total free play of the transmission downstream of the reducer, at the user side" causality="parameter" variability="tunable" initial="exact" unit="rad" displayUnit="deg" min="0.0" max="0.001" start="1e-5"/>
    <Float64 name="fault.coil_short_a" valueReference="202" description="Fraction of shorted turns in phase a (C_e,a = 1 - value)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.0" max="0.3" start="0.0"/>
    <Float64 name="fault.coil_short_b" valueReference="203" description="Fraction of shorted turns in phase b (C_e,b = 1 - value)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.0" max="0.3" start="0.0"/>
    <Float64 name="fault.coil_short_c" valueReference="204" description="Fraction of shorted turns in phase c (C_e,c = 1 - value)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.0" max="0.3" start="0.0"/>
    <Float64 name="fault.eccentricity" valueReference="205" description="Static rotor eccentricity ratio zeta: k_e,i scaled by (1 + zeta cos theta_r)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.0" max="0.3" start="0.0"/>
    <Float64 name="fault.friction_rate" valueReference="210" description="Growth of fault.friction_factor per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 10]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="-10000.0" max="10000.0" start="0.0"/>
    <Float64 name="fault.backlash_rate" valueReference="211" description="Growth of fault.backlash per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 0.001]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="rad/s" displayUnit="deg/s" min="-1.0" max="1.0" start="0.0"/>
    <Float64 name="fault.coil_short_a_rate" valueReference="212" description="Growth of fault.coil_short_a per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 0.3]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="-300.0" max="300.0" start="0.0"/>
    <Float64 name="fault.coil_short_b_rate" valueReference="213" description="Growth of fault.coil_short_b per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 0.3]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="-300.0" max="300.0" start="0.0"/>
    <Float64 name="fault.coil_short_c_rate" valueReference="214" description="Growth of fault.coil_short_c per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 0.3]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="-300.0" max="300.0" start="0.0"/>
    <Float64 name="fault.eccentricity_rate" valueReference="215" description="Growth of fault.eccentricity per simulated second: from the time the level (or this rate) is set, the level in force is the level set + rate * time since, clamped to [0, 0.3]; 0 = constant" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="-300.0" max="300.0" start="0.0"/>
    <Float64 name="supply.voltage" valueReference="1000" description="DC bus voltage V_dc of the power drive electronics; each phase relay applies +-V_dc/2" causality="parameter" variability="fixed" initial="exact" unit="V" min="1.0" max="1000.0" start="48.0"/>
    <Float64 name="motor.phase_resistance" valueReference="1001" description="Phase winding resistance R (line-to-line R_LL = 2 R)" causality="parameter" variability="fixed" initial="exact" unit="Ohm" min="0.0001" max="100.0" start="0.1"/>
    <Float64 name="motor.phase_inductance" valueReference="1002" description="Phase winding inductance L (line-to-line L_LL = 2 L)" causality="parameter" variability="fixed" initial="exact" unit="H" min="1e-6" max="1.0" start="0.0005"/>
    <Float64 name="motor.back_emf_constant" valueReference="1003" description="Per-phase back-EMF constant K_e (flat top of the trapezoid per rad/s of shaft speed); torque constant 2 K_e" causality="parameter" variability="fixed" initial="exact" unit="V.s/rad" min="0.0001" max="10.0" start="0.0443"/>
    <Int32 name="motor.pole_pairs" valueReference="1004" description="Number of pole pairs p; electrical angle theta_r = p theta_M" causality="parameter" variability="fixed" initial="exact" min="1" max="16" start="4"/>
    <Float64 name="motor.torque_max" valueReference="1005" description="Saturation of the electromagnetic motor torque T_max; friction levels are fractions of it" causality="parameter" variability="fixed" initial="exact" unit="N.m" min="0.001" max="1000.0" start="1.7"/>
    <Float64 name="motor.inertia" valueReference="1006" description="Inertia J_M of rotor plus gear train, at the motor shaft" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="1e-9" max="1.0" start="5e-5"/>
    <Float64 name="motor.damping" valueReference="1007" description="Viscous damping C_M at the motor shaft (bearings, windage, gear churning)" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" min="0.0" max="1.0" start="1e-5"/>
    <Float64 name="motor.friction_dynamic" valueReference="1008" description="Nominal dynamic (Coulomb) friction of motor and gears, as a fraction of T_max (the paper&apos;s CFR); scaled by fault.friction_factor" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="0.5" start="0.012"/>
    <Float64 name="motor.friction_static" valueReference="1009" description="Nominal static (break-away) friction of motor and gears, as a fraction of T_max; must be &gt;= the dynamic one" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="0.5" start="0.02"/>
    <Float64 name="gear.ratio" valueReference="1010" description="Reduction ratio tau = theta_M / theta_U" causality="parameter" variability="fixed" initial="exact" unit="1" min="1.0" max="10000.0" start="500.0"/>
    <Float64 name="transmission.stiffness" valueReference="1011" description="Torsional stiffness K_tr of the transmission downstream of the reducer, at the user side" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" min="100.0" max="1000000000.0" start="1000000.0"/>
    <Float64 name="transmission.damping" valueReference="1012" description="Structural damping C_tr of the transmission shaft, between the backlash output and the surface, at the user side" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" min="0.0" max="100000.0" start="100.0"/>
    <Float64 name="user.inertia" valueReference="1013" description="Inertia J_U of the control surface about its hinge" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="1e-6" max="1000.0" start="1.0"/>
    <Float64 name="user.damping" valueReference="1014" description="Viscous damping C_U of the surface (hinge bearings, aerodynamic damping)" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" min="0.0" max="100000.0" start="10.0"/>
    <Float64 name="user.friction_dynamic" valueReference="1015" description="Nominal dynamic friction of hinge and screw, as a fraction of the maximum torque at the user (T_max times gear.ratio); scaled by fault.friction_factor" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="0.5" start="0.008"/>
    <Float64 name="user.friction_static" valueReference="1016" description="Nominal static friction of hinge and screw, as a fraction of tau T_max; must be &gt;= the dynamic one" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="0.5" start="0.014"/>
    <Float64 name="user.stop_min" valueReference="1017" description="Lower hard stop of the surface (must be &lt; user.stop_max)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="-10.0" max="10.0" start="-0.5"/>
    <Float64 name="user.stop_max" valueReference="1018" description="Upper hard stop of the surface" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="-10.0" max="10.0" start="0.5"/>
    <Float64 name="load.hinge_stiffness" valueReference="1019" description="Aerodynamic hinge-moment stiffness: adds K_h theta_U to the load torque" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" min="0.0" max="1000000.0" start="0.0"/>
    <Float64 name="control.position_gain" valueReference="1020" description="Outer position loop gain K_p: user speed reference per rad of position error (times gear.ratio at the motor)" causality="parameter" variability="fixed" initial="exact" unit="1/s" min="0.0" max="10000.0" start="150.0"/>
    <Float64 name="control.speed_gain" valueReference="1021" description="Inner speed loop gain K_v: reference current per rad/s of motor speed error" causality="parameter" variability="fixed" initial="exact" unit="A.s/rad" min="0.0" max="1000.0" start="0.9"/>
    <Float64 name="control.current_max" valueReference="1022" description="Saturation I_max of the reference current" causality="parameter" variability="fixed" initial="exact" unit="A" min="0.01" max="1000.0" start="20.0"/>
    <Float64 name="pwm.hysteresis" valueReference="1023" description="Half-width of each phase relay&apos;s hysteresis band: switch to +V_dc/2 when I_ref,i - I_i &gt; band, to -V_dc/2 when &lt; -band" causality="parameter" variability="fixed" initial="exact" unit="A" min="0.001" max="100.0" start="0.5"/>
    <Float64 name="sensor.position_quantum" valueReference="1024" description="ADC quantisation step of the user position transducer (0 disables quantisation)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="0.0" max="0.01" start="1e-9"/>
    <Float64 name="sensor.speed_quantum" valueReference="1025" description="ADC quantisation step of the motor speed sensor (0 disables quantisation)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" displayUnit="deg/s" min="0.0" max="10.0" start="0.001"/>
    <Float64 name="sensor.position_noise" valueReference="1026" description="Amplitude of the uniform electrical noise on the position signal" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="0.0" max="0.01" start="0.0"/>
    <Float64 name="sensor.speed_noise" valueReference="1027" description="Amplitude of the uniform electrical noise on the speed signal" causality="parameter" variability="fixed" initial="exact" unit="rad/s" displayUnit="deg/s" min="0.0" max="100.0" start="0.0"/>
    <Float64 name="sensor.position_offset" valueReference="1028" description="Electrical offset of the position transducer" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="-0.1" max="0.1" start="0.0"/>
    <Int32 name="sensor.noise_seed" valueReference="1029" description="Seed of the noise generator; the same seed gives the same run" causality="parameter" variability="fixed" initial="exact" min="0" max="2147483647" start="1"/>
    <Float64 name="solver.step" valueReference="1030" description="Internal step h of the detailed model: each communication step is integrated with steps of h; a communication step that is not a multiple of h ends with a shortened last internal step, so the outputs are the state at exactly tc + hc. Sensors, controller and relays act at the grid points k h only, inputs set between grid points take effect from the next one (sample and hold), and the shortened step is a preview from the last grid point, so the state at a grid point does not depend on how the communication steps cut the run" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-8" max="5e-6" start="2e-6"/>
    <Float64 name="motor.short_contact_resistance" valueReference="1032" description="Contact resistance R_c of a turn-to-turn short (the insulation breakdown): a phase&apos;s shorted turns form a loop of resistance s R + R_c" causality="parameter" variability="fixed" initial="exact" unit="Ohm" min="1e-6" max="100.0" start="0.1"/>
    <Float64 name="motor.short_coupling" valueReference="1033" description="Magnetic coupling coefficient k between a phase&apos;s shorted turns and its healthy turns: mutual inductance M = k s (1 - s) L&apos; with L&apos; = 2/3 L, the phase inductance of the line formulation" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="0.999" start="0.95"/>
    <Float64 name="sensor.current_noise" valueReference="1034" description="Amplitude of the uniform electrical noise on each phase-current measurement the hysteresis relays compare with the reference, drawn afresh for each phase at every internal step" causality="parameter" variability="fixed" initial="exact" unit="A" min="0.0" max="10.0" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="" dependenciesKind=""/>
    <Output valueReference="11" dependencies="" dependenciesKind=""/>
    <Output valueReference="12" dependencies="" dependenciesKind=""/>
    <Output valueReference="13" dependencies="" dependenciesKind=""/>
    <Output valueReference="14" dependencies="" dependenciesKind=""/>
    <Output valueReference="15" dependencies="" dependenciesKind=""/>
    <Output valueReference="16" dependencies="" dependenciesKind=""/>
    <Output valueReference="17" dependencies="" dependenciesKind=""/>
    <Output valueReference="18" dependencies="" dependenciesKind=""/>
    <Output valueReference="19" dependencies="" dependenciesKind=""/>
    <Output valueReference="20" dependencies="" dependenciesKind=""/>
    <Output valueReference="21" dependencies="" dependenciesKind=""/>
    <Output valueReference="22" dependencies="" dependenciesKind=""/>
    <Output valueReference="23" dependencies="" dependenciesKind=""/>
    <Output valueReference="24" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="10" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="11" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="12" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="13" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="14" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="15" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="16" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="17" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="18" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="19" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="20" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="21" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="22" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="23" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="24" dependencies="" dependenciesKind=""/>
  </ModelStructure>
</fmiModelDescription>
