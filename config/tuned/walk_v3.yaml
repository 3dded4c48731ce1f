# The default: config/walk.yaml carries these values rounded to 2-3 digits, together
# with the CoM filter's origin-offset state (com_filter.q_offset_m2), which is what made backward
# walking work with them. As an overlay this file restores the unrounded values (nodes: --ros-args
# -p config_overlay:=tuned/walk_v3; in process: WalkConfig.load(read_overrides('tuned/walk_v3'))).
# Figures below were measured before the offset state existed (2-state CoM filter, shipped limits
# lifted; in-process loop, 30 s, seeds 0-2, bench/walk_directions.py): in place +0.003 m/s (then
# shipped -0.021), 0.1 -> 0.102..0.111, 0.2 -> 0.185..0.195, 0.25 m/s walked 30 s on every seed at
# 0.243..0.250, 0.1 sideways 0.094, 0.4 rad/s in place 0.90 of the command; backward -0.1 m/s walked
# only -0.029: the 2-state filter read about the commanded backward speed while the robot barely moved.
# Largest 0.1 s torso push survived, min over seeds 0-1 x push times 6.0 / 6.13 s [N s], shipped -> v3
# (bench/walk_push.py --seeds 0 1 --modes 0 0.2 --push-times 6.0 6.13 --iters 3): in place left 1.50 ->
# 2.00, right 1.75 -> 2.25, front 1.00 -> 1.50, behind 2.50 -> 2.25; at 0.2 m/s left 1.50 -> 2.00,
# right 1.00 -> 1.75, front 1.25 -> 1.25, behind 1.50 -> 2.00.
# Tuned walking parameters: a partial config/walk.yaml (same sections and keys), applied
# on top of it (WalkConfig.load(overrides) / ROS parameter config_overlay).
# Produced by: bench/tune.py --evaluations 80 --population 8 --sigma 0.2 --seeds 0 1 --phases 0.25 0.75 --push 1.2 --vx 0.2 --commands 0,0,0 0.1,0,0 ' -0.1,0,0' 0,0.1,0 0,0,0.4 0.25,0,0 --duration 10 --space config/tuned/space_v3.yaml --jobs 2 --csv bench/results/tune_v3_trials.csv --out /tmp/diag/walk_v3.yaml
# Best of 80 CMA-ES candidates (population 8, sigma 0.2, seed 0): trial 80, score 0.3034 (fall 0.000, push 0.000, speed 0.044, track 0.163, power 0.046); shipped configuration: 2.3222 (fall 0.010, push 0.000, speed 0.518, track 0.649, power 0.086).
# Objective weights: {'w_fall': 10.0, 'w_push': 5.0, 'w_speed': 3.0, 'w_track': 1.0, 'w_power': 0.2}; cases: seed 0 vx 0.2 m/s 10 s push 1.2 N s from left at phase 0.25; seed 0 vx 0.2 m/s 10 s push 1.2 N s from right at phase 0.75; seed 1 vx 0.2 m/s 10 s push 1.2 N s from front at phase 0.25; seed 1 vx 0.2 m/s 10 s push 1.2 N s from back at phase 0.75; seed 0 vx 0.0 m/s 10 s; seed 0 vx 0.1 m/s 10 s; seed 0 vx -0.1 m/s 10 s; seed 0 vx 0.0 m/s vy 0.1 m/s 10 s; seed 0 vx 0.0 m/s wz 0.4 rad/s 10 s; seed 0 vx 0.25 m/s 10 s; seed 1 vx 0.0 m/s 10 s; seed 1 vx 0.1 m/s 10 s; seed 1 vx -0.1 m/s 10 s; seed 1 vx 0.0 m/s vy 0.1 m/s 10 s; seed 1 vx 0.0 m/s wz 0.4 rad/s 10 s; seed 1 vx 0.25 m/s 10 s.
lipm_model:
  phase_duration_s: 0.2634434058403211
  phase_shorten_s_per_mps: 0.1261747696818957
swing:
  step_height_m: 0.018835359150802325
  step_height_per_travel_m_per_m: 0.09009463101039061
  reach_fraction: 0.9965500756548553
lipm:
  origin_x_min_m: -0.008175307173142035
  origin_x_max_m: 0.040381146652310435
speed:
  kp_rad_per_mps: 0.2770647596649138
  ki_rad_per_m: 0.3032848562818839
gait:
  torso_pitch_offset_rad: 0.022153817498834515
