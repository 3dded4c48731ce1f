# Cart-table ZMP preview control (thesis 5.3.1, Kajita 2003; nao_walk.preview) and its use as
# the "preview" walking strategy of the lipm_model node (nao_walk.strategies.preview_strategy).
# Loaded with nao_walk.description.resources.load_config('preview'); the node exposes each key
# as a ROS parameter '<section>.<key>'.
preview:
  sample_time_s: 0.01       # T: the controller cycle (thesis Fig. 5.8: 10 ms)
  com_height_m: 0.26        # z_c: our pendulum height (lipm.com_height_m; Fig. 5.8 used 0.24)
  gravity_mps2: 9.81
  horizon_steps: 100        # N: 1 s preview
  r_weight: 1.0e-4          # R  (thesis)
  qx_weight: 0.01           # Qx = 0.01 I3 (thesis)
  qe_weight: 0.25           # Qe (thesis)
