# tuner space for walking v3: phase, lift and origin range over forward, backward, sideways,
# turning and in-place cases (bench/tune.py --space config/tuned/space_v3.yaml --commands ...)
lipm_model.phase_duration_s: [0.2, 0.3]
lipm_model.phase_shorten_s_per_mps: [0.0, 0.2]
swing.step_height_m: [0.015, 0.04]
swing.step_height_per_travel_m_per_m: [0.0, 0.3]
swing.reach_fraction: [0.75, 1.0]
lipm.origin_x_min_m: [-0.03, 0.0]
lipm.origin_x_max_m: [0.02, 0.06]
speed.kp_rad_per_mps: [0.0, 0.4]
speed.ki_rad_per_m: [0.0, 1.5]
gait.torso_pitch_offset_rad: [-0.03, 0.05]
