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
preview_model:
  phase_s: 0.30             # fixed single-support duration (step timing never adapts); the
                            # 3D-LIPM's nominal phase at lateral_y0_m 0.035 m is 0.299 s
  transition_s: 0.02        # ZMP moves to the next foot within this double-support ramp
  zmp_x_m: 0.01             # ZMP point ahead of the ankle in each sole (sole x -0.051..0.099)
  zmp_y_inward_m: 0.0       # ZMP point offset towards the other foot
  measurement_gain: 0.05    # closed loop: share of the estimate's fast position innovation fed into the servo state per cycle (0 = open loop; 0.05 walked 0.15 m/s, 0 fell)
  measurement_velocity_gain: 0.0  # the same for the velocity estimate (0.05 with position: falls in place within 3 s)
  bias_time_s: 1.0          # time constant of the slow estimate-minus-servo offset that is not fed back
  final_step_max_m: 0.02    # stopping: last phase once the planned |s_x| is below this
  final_settle_s: 0.4       # last phase: stand this long after the ZMP reached the feet' midpoint
# walk.yaml values the preview strategy runs with (applied by nao_compare and by the graph when
# lipm_model.strategy is preview): the torso-pitch speed PI fights the fixed footsteps (0.15 m/s
# fell at 3.4 s with it, walked 10 s without)
walk_overrides:
  gait:
    speed_control: false
