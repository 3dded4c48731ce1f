# NOT shipped: this best candidate still falls at 0.3 m/s (and at 0.25 m/s after 8.3 s, seed 0, 20 s);
# kept as the record of the run below (trials: bench/results/tune_v2_trials.csv, not in git).
# Tuned walking parameters: a partial config/walk.yaml (same sections and keys), applied
# on top of it (WalkConfig.load(overrides) / ROS parameter config_overlay).
# Produced by: bench/tune.py --evaluations 96 --population 8 --sigma 0.25 --seeds 0 1 --phases 0.5 --push 0 --vx 0.3 --duration 10 --space config/tuned/space_v2.yaml --jobs 1 --csv bench/results/tune_v2_trials.csv --out config/tuned/walk_v2.yaml
# Best of 96 CMA-ES candidates (population 8, sigma 0.25, seed 0): trial 80, score 6.4757 (fall 0.531, push 0.000, speed 0.054, track 0.984, power 0.121); shipped configuration: 10.0684 (fall 0.672, push 0.000, speed 0.396, track 2.140, power 0.111).
# Objective weights: {'w_fall': 10.0, 'w_push': 5.0, 'w_speed': 3.0, 'w_track': 1.0, 'w_power': 0.2}; cases: seed 0 vx 0.3 m/s 10 s; seed 1 vx 0.3 m/s 10 s.
lipm_model:
  phase_duration_s: 0.24195429750525366
  phase_shorten_s_per_mps: 0.15608035525977726
lipm:
  origin_x_min_m: -0.01522315644034414
  origin_x_max_m: 0.0357154153663737
swing:
  step_height_m: 0.03879343334569652
  lead_s: 0.007821952282772148
speed:
  kp_rad_per_mps: 0.2105434318194953
  ki_rad_per_m: 0.25874882750399264
  max_pitch_rad: 0.09741593806031769
gait:
  accel_x_mps2: 0.11318445640541833
  com_lean_s: 0.012879152409340879
balance:
  ankle_pitch_gain_s: 0.015936915297276852
