# NOT SHIPPED: 30 s checks (bench/walk_directions.py --overrides <this set>, seeds 0-2) drifted
# +0.072..+0.079 m/s in place, reached only 0.14-0.15 m/s at 0.2/0.25/0.3 commanded and fell in
# 3 of 3 runs at vx 0.2 + wz 0.4; the shipped walk.yaml stays (a 20 s tuner run, tune_v5, found
# nothing better in 16 candidates and was stopped).
# Tuned walking parameters: a partial config/walk.yaml (same sections and keys), applied
# on top of it (WalkConfig.load(overrides) / ROS parameter config_overlay).
# Produced by: bench/tune.py --evaluations 64 --population 8 --sigma 0.15 --seeds 0 1 --phases 0.25 0.75 --push 1.2 --vx 0.2 --commands 0,0,0 0.3,0,0 0.35,0,0 ' -0.15,0,0' 0,0.15,0 0.2,0,0.4 --duration 12 --space config/tuned/space_v4.yaml --jobs 2 --csv bench/results/tune_v4.csv --out config/tuned/walk_v4.yaml
# Best of 64 CMA-ES candidates (population 8, sigma 0.15, seed 0): trial 64, score 2.1759 (fall 0.054, push 0.000, speed 0.240, track 0.899, power 0.079); shipped configuration: 4.1972 (fall 0.213, push 0.000, speed 0.343, track 1.025, power 0.064).
# Objective weights: {'w_fall': 10.0, 'w_push': 5.0, 'w_speed': 3.0, 'w_track': 1.0, 'w_power': 0.2}; cases: seed 0 vx 0.2 m/s 12 s push 1.2 N s from left at phase 0.25; seed 0 vx 0.2 m/s 12 s push 1.2 N s from right at phase 0.75; seed 1 vx 0.2 m/s 12 s push 1.2 N s from front at phase 0.25; seed 1 vx 0.2 m/s 12 s push 1.2 N s from back at phase 0.75; seed 0 vx 0.0 m/s 12 s; seed 0 vx 0.3 m/s 12 s; seed 0 vx 0.35 m/s 12 s; seed 0 vx -0.15 m/s 12 s; seed 0 vx 0.0 m/s vy 0.15 m/s 12 s; seed 0 vx 0.2 m/s wz 0.4 rad/s 12 s; seed 1 vx 0.0 m/s 12 s; seed 1 vx 0.3 m/s 12 s; seed 1 vx 0.35 m/s 12 s; seed 1 vx -0.15 m/s 12 s; seed 1 vx 0.0 m/s vy 0.15 m/s 12 s; seed 1 vx 0.2 m/s wz 0.4 rad/s 12 s.
lipm_model:
  phase_duration_s: 0.2812574230521044
  phase_shorten_s_per_mps: 0.12281541215193899
swing:
  step_height_m: 0.014300966961458127
  step_height_per_travel_m_per_m: 0.2381323993295899
  reach_fraction: 0.9720918484662425
lipm:
  origin_x_min_m: -0.0030597154283827713
  origin_x_max_m: 0.0377631680700069
speed:
  kp_rad_per_mps: 0.2887779372714429
  ki_rad_per_m: 0.2661522673770112
gait:
  torso_pitch_offset_rad: 0.04840246555600814
