# Walking core parameters (nao_walk.lipm.phase / gait / swing_foot / speed_controller / com_filter /
# tilt_filter / support_foot). Units in the names; frames: support-foot ground frame (origin on
# the floor below the support ankle, x forward along the foot, y left, z up).
# Loaded by nao_walk.gait.engine.WalkConfig.from_dict(nao_walk.description.resources.load_config('walk')); nodes
# expose each key as a ROS parameter '<section>.<key>'.
# Provenance of the walking set: the values marked 'tuned (v3 run)' plus the swing
# apex are trial 80 of `bench/tune.py --evaluations 80 --population 8 --sigma 0.2 --seeds 0 1
# --phases 0.25 0.75 --push 1.2 --vx 0.2 --commands 0,0,0 0.1,0,0 ' -0.1,0,0' 0,0.1,0 0,0,0.4
# 0.25,0,0 --duration 10 --space config/tuned/space_v3.yaml` (config/tuned/walk_v3.yaml, here
# rounded to 2-3 digits); com_filter.q_offset_m2 / lateral_offset, lipm.step_y_extra_max_m and
# the speed limits were set by hand after it, each measured with bench/walk_directions.py.
lipm:
  com_height_m: 0.26            # pendulum height z_c (thesis used 0.265 in 8.3)
  gravity_mps2: 9.81
  lateral_y0_m: 0.035           # |x_0,y|: CoM-origin distance at the lateral velocity reversal
  min_lateral_y0_m: 0.008       # overswing limit (Fig. 8.2): |y0| never below this
  foot_separation_m: 0.10       # nominal lateral sole distance (2 * HipOffsetY)
  # pendulum origin (= ZMP) region inside the foot; sole outline (nao_facts foot.sole_outline_left_foot)
  # x_range [-0.05072, 0.09942]: heel margin 0.0257, toe margin 0.0544 (toe FSR row at 0.070)
  origin_x_min_m: -0.008  # tuned (bench/tune.py v3 run, trial 80); -0.010 before
  origin_x_max_m: 0.040  # tuned (v3 run); 0.045 before
  origin_y_inward_m: 0.0        # origin offset towards the other foot (inner edge at 0.03877)
  origin_y_outward_max_m: 0.025 # lateral ankle strategy on overswing (outer edge at 0.05002); 0 = thesis
  step_x_min_m: -0.08             # backward step limit (push recovery)
  step_x_max_m: 0.12              # 0.12 m per 0.29 s phase = 0.41 m/s max
  step_y_extra_max_m: 0.10      # lateral step beyond foot_separation_m; 0.085 walked 0.15 m/s sideways at 0.119-0.123, 0.10: 0.126-0.132, 0.115: 0.120-0.124 (30 s, seeds 0-2)
  step_theta_max_rad: 0.5        # 0.35 capped turning in place at 0.48 rad/s; 0.5: 0.60 at a 0.8 command (30 s, seeds 0-2)
  min_half_phase_s: 0.04        # shortest t_e when a step is widened to keep eq. 8.7 solvable
  origin_freeze_s: 0.015        # keep r_x this close to t_e (eq. 5.15 becomes singular)
  dead_time_s: 0.04             # command-to-motor dead time, predicted ahead (eq. 8.22)
lipm_model:
  # lateral amplitude grows with forward speed (faster cadence when walking faster): in MuJoCo
  # 0.035 m walks in place for 30 s but reaches only 0.15 m/s at a 0.2 m/s command; 0.042 m
  # tracks 0.2 m/s but drifts backwards and falls in place
  lateral_y0_gain_s: 0.035      # |x_0,y| = lipm.lateral_y0_m + gain * |v_x|: 0.042 m at 0.2 m/s
  lateral_y0_max_m: 0.048
  # phase duration as a parameter (> 0): |x_0,y| = D / (2 cosh(k T / 2)) for the nominal phase
  # T = max(phase_duration_s - phase_shorten_s_per_mps |v_x|, phase_duration_min_s);
  # 0 = the lateral_y0 rule above (0.048 m gives a 0.09 s phase), bounded by the minimum too
  phase_duration_s: 0.263  # tuned (v3 run); 0 before (the lateral_y0 rule)
  phase_shorten_s_per_mps: 0.126  # tuned (v3 run): 0.232 s at 0.25 m/s
  phase_duration_min_s: 0.2
  final_step_max_m: 0.02        # stopping: plan the last phase once the planned |s_x| is below this
  final_timeout_phases: 2.0     # last phase longer than this x nominal phase: stand anyway
  # thesis 8.4 alternative x update (fit of the last positions, origin fixed) instead of eq. 5.15
  alternative_x: false
  alternative_window: 12        # samples of the least-squares fit (2 = thesis two-point: falls at 3 mm noise)
  alternative_speed_gain: 0.5   # 0 = thesis step (speed neutral, only torso tilt regulates)
  # step and turn follow the measured cadence: v_x, w_z x (mean of the last two phase durations /
  # nominal phase), bounded to [1/r, r]; 1 = thesis (nominal phase). In-process, 30 s, noise
  # seeds 0-5: 0.35 m/s walked on 6 of 6 seeds (1: 1 of seeds 0-2; w_z alone scaled: 3 of 6), turning in place 0.4 rad/s at
  # 0.99-1.00 of it (1: 1.09-1.11), vx 0.2 + wz 0.4 at 1.10-1.12 (1: 1.23-1.25); r 1.15 and 1.4
  # walked 0.35 m/s on 1 of 3 seeds 0-2
  cadence_ratio_max: 1.25
  open_loop_after_s: 0.025      # node: no /walk/com_state for this long -> run the model open loop
  # support switch on measured load transfer (FSR, cells weighted outer 0.8 / inner 0.3) instead
  # of at the model time t_e; the next phase starts from the measured CoM at the switch
  # off: 10 s in-process runs, seed 0/1 (machine loaded): 0.2 m/s 0.175 m/s true (clock switch
  # 0.205-0.211), one fall at 10.9 s; 0.3 m/s falls at 3.0-5.0 s either way
  switch_on_load: false
  load_share_min: 0.5           # weighted share of both feet's force the new support foot must carry
  load_force_min_n: 5.0         # ... and at least this force [N]
  min_phase_fraction: 0.5       # no load switch before this fraction of the planned phase
  max_overtime_s: 0.1           # past t_e without load transfer this long: switch anyway
gait:
  # limits: every one walked 30 s on noise seeds 0-2 (bench/walk_directions.py, cadence-matched
  # steps, swing apex ceiling): 0.35 m/s at 0.359-0.360 true, and the demo (0.7 N s push at
  # 12 s) at 0.35 walked 6.87 m through the graph without a fall (before the ceiling it fell at
  # ~19 s); 0.4 walks 0.377 on seed 0 and falls at 14.2 / 12.5 s on seeds 1 / 2, so the limit
  # is 0.35; -0.15 at -0.154..-0.157; 0.15 m/s sideways at 0.124-0.129; 0.8 rad/s at 0.94-0.96
  max_forward_speed_mps: 0.35
  max_backward_speed_mps: 0.15
  max_side_speed_mps: 0.15
  max_yaw_rate_radps: 0.8
  accel_x_mps2: 0.4
  accel_y_mps2: 0.3
  accel_yaw_radps2: 1.0
  start_shift_s: 0.6            # weight shift before the first step
  stand_settle_s: 0.3
  sensor_timeout_s: 0.1         # no CoM state for this long -> stop and stand
  stop_speed_eps_mps: 0.02
  max_swing_speed_mps: 1.5      # rate limit of the swing-sole target in x/y
  arm_swing_rad_per_m: 2.0      # ShoulderPitch offset per metre of foot x difference
  torso_pitch_offset_rad: 0.022  # constant torso pitch added to the PI output (tuned, v3 run)
  com_lean_s: 0.0               # CoM target ahead of the model by this x forward command [s]
  fallen_stiffness: 0.1
  auto_start: true              # a non-zero command starts walking from stand
  speed_control: true
  speed_measure: com            # PI input: com (thesis: mean CoM velocity) | stride (step / phase)
swing:
  # swing apex h = step_height_m + step_height_per_travel_m_per_m * (planar sole travel [m]).
  # 0.03 constant (before the v3 set): in place drifted -0.021 m/s backwards, and backward
  # walking rode on that drift; the tuned low apex removes the drift, and with the CoM filter's
  # origin-offset state (com_filter.q_offset_m2) backward walking no longer needs it
  step_height_m: 0.019
  step_height_per_travel_m_per_m: 0.090
  # ceiling of the travel term (apex 0.028 m from 0.10 m of travel, i.e. from ~0.2 m/s): the
  # 0.039 m apex of 0.4 m/s asked the swing knee for ~8 rad/s (6.4 rad/s motor), the sole lagged
  # and landed heel first. With it 0.35 m/s walks 0.359-0.360 (was 0.335-0.347) and 0.4 falls at
  # 12-14 s or not (was 5.5-8.8 s). A lower gain (0.04) instead did as well at speed but tripled
  # the curve's odometry yaw error (vx 0.15 + wz 0.3, 20 s: 0.30-0.37 rad against 0.01-0.11)
  step_height_travel_max_m: 0.009
  # dead time d (lipm.dead_time_s + lead_s) in the swing: shift = the trajectory at elapsed + d
  # (at each switch the command jumps d/T into the swing: the knee ~0.4 rad in one 10 ms cycle,
  # commanded up to 47 rad/s against a 6.4 rad/s motor); compress = runs in T - d from the switch,
  # continuous (knee peak 18 rad/s). compress with step_height_m 0.025 (30 s, seeds 0-2,
  # bench/walk_directions.py): 0.1 m/s 0.101-0.104 true (shift 0.062-0.066), 0.2 m/s 0.193-0.197
  # (shift 0.211-0.231), in place -0.017 (-0.021), but -0.1 m/s only -0.064..-0.073 (-0.105) and
  # the 0.2 m/s push from behind min 0.25 N s (1.5; bench/walk_push.py, 2 seeds x 2 push times):
  # kept at shift
  timing: shift
  reach_fraction: 0.99  # x/y/yaw target reached at 99 % of the phase (tuned, v3 run; 0.8: 1 of 3 noise seeds survived 0.2 m/s)
  overtime_descent_mps: 0.1     # switch_on_load: waiting for load past t_e, the sole goes on down ...
  overtime_depth_m: 0.01        # ... at most this far below the floor
  contact_hold_progress: 0.5    # FSR contact of the swing foot after this progress: x/y/yaw held
  # the swing sole lags its target by ~70-80 ms (40 ms dead time + servo lag): at the switch it is
  # still ~1 cm up and 0.1 rad toe-down (0.2 m/s, seed 0); lead_s 0.03-0.04 lands it flat at t_e
  # and without the PI walks +0.09 m/s at a 0.2 command (-0.11 with lead 0), but with the PI on
  # it fell within 2-4 s at 0.2 and 0.3 m/s (10 s runs, seed 0): kept at 0
  lead_s: 0.0                   # swing trajectory ends this much before the switch (servo lag) [s]
speed:
  kp_rad_per_mps: 0.277  # tuned (v3 run); 0.15 before
  ki_rad_per_m: 0.303  # tuned (v3 run); 0.6 before
  max_pitch_rad: 0.12
  min_command_mps: 0.03         # in place the PI decays: drift +0.050 -> -0.021 m/s (3 seeds, 30 s)
com_filter:
  q_pos_m2: 1.0e-7              # per 10 ms cycle
  q_vel_m2ps2: 1.0e-5
  r_pos_m2: 2.5e-5              # 5 mm std
  init_pos_var_m2: 1.0e-4
  init_vel_var_m2ps2: 1.0e-2
  com_height_m: 0.26
  gravity_mps2: 9.81
  model: lipm                   # prior mean: lipm (thesis: model prediction) | cv
  covariance: lipm              # covariance propagation: lipm (consistent) | cv (thesis A matrix)
  q_offset_m2: 1.0e-7  # origin-offset state b (x'' = k^2 (x - r - b)) per 10 ms; 0 = off (thesis 2-state filter)
  init_offset_var_m2: 1.0e-4
  lateral_offset: mirror_mean   # b_y at a switch: mirror_mean | mirror (consistent: learns the inward ZMP, falls) | reset
tilt_filter:
  q_angle_rad2ps: 1.0e-4
  q_bias_rad2ps3: 1.0e-6
  r_fk_rad2: 4.0e-4
  r_acc_rad2: 4.0e-3
  accel_gate_mps2: 1.0
  use_accelerometer: false
  gravity_mps2: 9.81
support:
  min_contact_force_n: 3.0
  switch_fraction: 0.75
  gait_switch_fraction: 0.55
odometry:
  # /odom chains the sole poses through the sole that carries the load (FSRs), not through the
  # gait's support: at the gait's switch the new support sole is still ~1 cm up and turning (servo
  # lag), and FK then measures a step the foot has not finished
  handover_share: 0.5           # the other sole takes over once its share of the FSR load exceeds this
  handover_min_force_n: 20.0    # ... while the FSRs carry at least this much in all [N]
  handover_max_lag_s: 0.15      # FSRs silent this long after the gait's switch: follow the gait [s]
  # slip of the anchor sole about the vertical from a yaw-rate gyro (V5/V6; a V3.3 has none)
  yaw_gyro: false               # true: the robot's gyro measures the yaw rate (z axis)
  slip_firm_force_n: 35.0       # anchor sole below this FSR force: its turning on the floor is tracked [N]
  gyro_bias_time_s: 2.0         # yaw-rate bias learnt with both soles loaded, this time constant [s]
balance:
  # support-leg gyro feedback (nao_walk.gait.ankle_balance): offset = -gain * filtered rate.
  # In-process only (the node graph does not apply it yet). 0.05/0.03 halves the support sole's
  # pitch rms at 0.25 m/s (0.053 -> 0.022 rad) but walks slower (0.2 m/s: 0.148-0.157 true) and
  # does not keep 0.3 m/s up (falls 3.6-5.0 s, seed 0/1, 10 s): off
  ankle_pitch_gain_s: 0.0       # rad per rad/s of torso pitch rate at the support AnklePitch
  ankle_roll_gain_s: 0.0        # rad per rad/s of torso roll rate at the support AnkleRoll
  hip_pitch_gain_s: 0.0         # rad per rad/s of torso pitch rate at the support HipPitch
  filter_time_s: 0.02           # gyro low-pass time constant
  lead_s: 0.0                   # rate predicted this far ahead (command dead time)
  max_offset_rad: 0.1
kinematics:
  ik_iterations: 3              # CoM fixed-point iterations of the whole-body IK (thesis 8.2: 3)
  ik_tolerance_m: 1.0e-4        # stop iterating below this CoM error
  # HipPitch commands move at most this x its no-load speed (URDF velocity, 6.40 rad/s) per
  # cycle, AnklePitch keeping the sole's orientation (nao_walk.kinematics.hip_pitch_rate); 0 = off.
  # 0.75 (4.8 rad/s): 0.3 m/s walks 30 s on seeds 0-2 at 0.299-0.302 (off: 2 of 3 fall within 5 s)
  hip_pitch_rate_fraction: 0.75
fall:
  # walking_engine's fall detector on the low-passed torso tilt. In MuJoCo foot impacts swing
  # the 0.3 s filtered tilt up to 0.60 rad while upright; after a real fall it passes 1.0 rad
  # 0.09 s after the simulator's own fall flag.
  tilt_limit_rad: 0.9           # ~52 deg; the sim's ground-truth flag uses 60 deg
  tau_s: 0.3
  hold_s: 0.1
