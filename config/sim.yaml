# Simulated NAO H25 V3.3 behind a DCM-style bridge (nao_sim_bridge). Defaults of the sim_bridge ROS
# parameters (scalars below) and of nao_sim_bridge.sim_config.SimConfig (everything).
# Units are in the key names. Motor numbers: ../shared/nao/nao_facts.yaml (joints.V3.3 motor_V33,
# source Aldebaran 'T2 - Motors - V3.3'); modelling choices are marked CHOICE with the reason.

# --- timing -----------------------------------------------------------------------------------
dcm_cycle_s: 0.01             # V3.3 DCM cycle (DCM/TargetCycleTime 10 ms); 0.012 = V6 LoLA (sim_bridge
                              # parameter dcm_cycle_s:=0.012: the whole walk at the V6 cycle; fake_lola uses it)
physics_timestep_s: 0.002     # CHOICE: 5 substeps per DCM cycle; 1 ms also stable (see test_sim_robot)
dead_time_s: 0.04             # command leaves the controller -> motor reacts (FIFO of DCM outputs)
sensor_delay_s: 0.0           # optional: sensors published this much after they were sampled
integrator: implicitfast      # CHOICE: implicit in velocity (actuator kv, joint damping), cheap

# --- contact ----------------------------------------------------------------------------------
floor_friction: [1.0, 0.005, 0.0001]   # sliding, torsional, rolling; ~1.0 = rubber sole on carpet
                                       # (every geom has MuJoCo's default condim 3, so only the sliding
                                       # term acts: a flat sole resists turning through its corner
                                       # contacts; condim 4, which adds the torsional term, gave no
                                       # consistent gain in 60 s straightness, seeds 0-2)
contact_solref: [0.004, 1.0]           # CHOICE: stiff ground (time constant 2 x timestep), damping ratio 1
hip_yaw_pitch_solref: [0.004, 1.0]     # equality RHipYawPitch == LHipYawPitch (URDF mimic), stiffened

# --- actuators --------------------------------------------------------------------------------
# Position servo per joint (one for the HipYawPitch pair, on LHipYawPitch):
#   tau = s * (clip(kp * (q_ref - q), +-stall_torque) - kv * qdot)              (s = stiffness 0..1)
#   (a voltage-controlled DC motor: P controller on the duty cycle, saturating at full voltage)
#   kp = stall_torque / saturation_error   CHOICE: full voltage at saturation_error_rad position error
#   kv = stall_torque / noload_speed       = slope of the DC motor's torque-speed line (back EMF, from
#                                             the motor data, not tuned): unloaded speed <= no-load speed
position_saturation_error_rad: 0.06
motors:   # per joint suffix (L/R dropped): stall torque x ratio (no gear losses) [N m], no-load speed [rad/s]
  HeadYaw:       {stall_torque_nm: 2.269, noload_speed_rad_s: 8.29284}    # RE-Max 17, 150.27
  HeadPitch:     {stall_torque_nm: 2.616, noload_speed_rad_s: 7.19412}    # RE-Max 17, 173.22
  ShoulderPitch: {stall_torque_nm: 2.269, noload_speed_rad_s: 8.29284}
  ShoulderRoll:  {stall_torque_nm: 2.616, noload_speed_rad_s: 7.19412}
  ElbowYaw:      {stall_torque_nm: 2.269, noload_speed_rad_s: 8.29284}
  ElbowRoll:     {stall_torque_nm: 2.616, noload_speed_rad_s: 7.19412}
  WristYaw:      {stall_torque_nm: 0.7642, noload_speed_rad_s: 24.6229}   # RE-Max 17, 50.61
  Hand:          {stall_torque_nm: 0.5472, noload_speed_rad_s: 34.3865}   # RE-Max 17, 36.24
  HipYawPitch:   {stall_torque_nm: 11.98, noload_speed_rad_s: 4.16174}    # RE-Max 24, 201.3
  HipRoll:       {stall_torque_nm: 11.98, noload_speed_rad_s: 4.16174}
  HipPitch:      {stall_torque_nm: 7.786, noload_speed_rad_s: 6.40243}    # RE-Max 24, 130.85
  KneePitch:     {stall_torque_nm: 7.786, noload_speed_rad_s: 6.40243}
  AnklePitch:    {stall_torque_nm: 7.786, noload_speed_rad_s: 6.40243}
  AnkleRoll:     {stall_torque_nm: 11.98, noload_speed_rad_s: 4.16174}
# CHOICE joint passive terms (always on, also at stiffness 0): armature = reflected rotor inertia
# (rotor inertia x ratio^2, order of magnitude: RE-Max 24 ~1e-7 kg m^2 x 130..201^2 ~ 0.002..0.004;
# rounded up for integration stability), damping/frictionloss = gear train losses. HULKs' V6 model
# uses armature 0.045, damping 1.084, frictionloss 0.03 for all joints (much heavier).
joint_armature_leg_kg_m2: 0.01
joint_armature_arm_kg_m2: 0.002
joint_damping_nms_rad: 0.05
joint_frictionloss_nm: 0.02
standing_stiffness: 1.0

# --- sensors (noise_enabled false = ideal sensors; the seed makes noisy runs repeatable) ----------
noise_enabled: true
noise_seed: 0
encoder_bits: 12                 # magnetic rotary encoder, 4096 counts/turn -> 1.53 mrad steps
encoder_noise_std_rad: 0.0       # on top of the quantisation
gyro_axes: 2                     # V3.3: 2-axis (x, y); 3 = V5/V6 3-axis gyro
gyro_scale_error_rel: 0.05       # '5 % precision': per-axis scale factor drawn once, uniform +-5 %
gyro_bias_std_rad_s: 0.005       # per-axis constant bias drawn once (normal)
gyro_noise_std_rad_s: 0.003      # white noise per sample
gyro_range_rad_s: 8.73           # ~500 deg/s
accel_scale_error_rel: 0.01      # '1 % precision'
accel_bias_std_m_s2: 0.02
accel_noise_std_m_s2: 0.02
accel_range_m_s2: 19.6           # ~2 g
fsr_scale_error_rel: 0.2         # FSR error model: per-cell gain uniform +-20 % drawn once
fsr_noise_std_n: 0.1
fsr_range_n: [0.0, 25.0]

# --- ground truth, safety, pushes ---------------------------------------------------------------
fallen_torso_height_m: 0.2       # base_link origin below this height ...
fallen_tilt_deg: 60.0            # ... or torso z axis tilted more than this -> fallen (latched until reset)
command_timeout_s: 0.5           # no command for this long [sim s] -> drop pending points, hold posture
default_push_body: base_link

# --- node ---------------------------------------------------------------------------------------
clock_mode: lockstep             # lockstep | realtime
lockstep_timeout_s: 0.5          # wall time to wait for the answer of a cycle before counting a miss
lockstep_free_after_misses: 5    # consecutive misses -> stop waiting until a matching answer arrives
realtime_factor: 1.0             # realtime mode: sim seconds per wall second
viewer: false                    # passive MuJoCo viewer (needs DISPLAY)
publish_ground_truth: true
# node-only (not in SimConfig):
start_on_request: false          # lockstep: hold cycle 0 until /sim/start is called (nao_scenario: identical runs)
startup_wait_s: 0.0              # lockstep: wait up to this long [wall s] for a controller before cycle 0
start_peers: ''                  # lockstep: comma-separated node names whose sensor readers must be matched before cycle 0 (nao_scenario: state_estimator)
record_path: ''                  # '' = off; a directory (PNG frames) or *.mp4 (needs ffmpeg)
record_every_n: 4                # record every n-th DCM cycle (4 -> 25 fps)
max_push_force_n: 1000.0         # /sim/push with a larger |force| is rejected (MuJoCo goes unstable) [N]
max_push_torque_nm: 100.0        # ... or a larger |torque| [N m]
max_command_age_s: 0.5           # commands stamped further than this before the sim time are rejected [s]
