# Goal walking: planner and path follower (nao_walk.planning), goal_walker node.
# The single source of these defaults (nao_walk.description.params.config_defaults: the classes
# SpeedLimits, PlannerParams, SamplingParams, FollowerParams, WalkerParams read their sections
# here); the goal_walker node exposes each key as a ROS parameter '<section>.<key>'.
# Frames: the plan lives in 'odom' (REP-105).
limits:                         # speeds plans and follower use (below gait.max_*: 0.20, 0.15, 0.15, 0.8)
  forward_mps: 0.15
  backward_mps: 0.04
  side_mps: 0.06                # side steps: 0.41 m in 10 s at 0.05 m/s (README)
  yaw_rate_radps: 0.4
planner:
  turning_radius_m: 0.4         # Dubins circles; >= forward / yaw_rate keeps arcs at full speed
  switch_s: 0.5                 # time charged per change of segment (ramp down/up at gait.accel_*)
  use_dubins: true
  use_turn_in_place: true
  use_shift: true
sampling:                       # sampled path for the follower and /plan
  spacing_m: 0.02
  spacing_rad: 0.05
  heading_weight_m_per_rad: 0.15   # pose-space progress: 1 rad of turning counts as 0.15 m
follower:
  lookahead_m: 0.25
  final_approach_m: 0.25        # heading control (omnidirectional P) this close to the goal
  position_tolerance_m: 0.04    # arrival (odometry)
  yaw_tolerance_rad: 0.08
  position_gain_per_s: 1.0
  yaw_gain_per_s: 1.5
  decel_mps2: 0.1               # slow-down: v <= sqrt(2 a d)
  min_speed_mps: 0.03
  turn_speed_mps: 0.1           # pure pursuit turns with at least this speed's curvature
  timeout_factor: 2.0           # abort after factor * planned time + margin
  timeout_margin_s: 20.0
goal_walker:
  max_goal_distance_m: 10.0     # farther goals are rejected
  quaternion_tolerance: 0.01    # | |q| - 1 | above this: goal rejected as not normalised
  odom_timeout_s: 0.5           # no /odom this long while walking: goal aborted, walk stopped
  progress_period_s: 0.1        # ~/progress period (node clock)
  stop_on_arrival: true         # call walk/stop after arrival, cancel or lost odometry
  foreign_cmd_vel_aborts: true  # a /cmd_vel this node did not send aborts the goal
