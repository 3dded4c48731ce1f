# tuner space for walking v4: the v3 space (narrowed around the shipped set), aimed
# at 0.3 m/s forward with the origin-offset CoM filter shipped
# (bench/tune.py --space config/tuned/space_v4.yaml --commands ...)
lipm_model.phase_duration_s: [0.2, 0.3]
lipm_model.phase_shorten_s_per_mps: [0.0, 0.2]
swing.step_height_m: [0.012, 0.035]
swing.step_height_per_travel_m_per_m: [0.0, 0.3]
swing.reach_fraction: [0.8, 1.0]
lipm.origin_x_min_m: [-0.025, 0.0]
lipm.origin_x_max_m: [0.02, 0.06]
speed.kp_rad_per_mps: [0.0, 0.5]
speed.ki_rad_per_m: [0.0, 1.0]
gait.torso_pitch_offset_rad: [-0.01, 0.06]
