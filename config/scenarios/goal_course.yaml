name: goal_course
description: >
  Goal walking (goal_walker on /odom): 2 m ahead, then 1 m to the left of that turned 90 deg,
  then back to the start facing the start heading. Goals in the odom frame; summary.json
  'goals' has the arrival figures by ground truth, goals.png the plans, odometry and ground truth.
  Planned 13.3 s (straight), 11.1 s (turn, straight), 25.0 s (LSL) at config/goal.yaml limits.
duration_s: 68.0
sim: {noise_enabled: true, dead_time_s: 0.04}
timeline:
  - {t_s: 1.0, goal: {x_m: 2.0, y_m: 0.0, yaw_rad: 0.0, frame: odom}}
  - {t_s: 21.0, goal: {x_m: 2.0, y_m: 1.0, yaw_rad: 1.5708, frame: odom}}
  - {t_s: 37.0, goal: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0, frame: odom}}
