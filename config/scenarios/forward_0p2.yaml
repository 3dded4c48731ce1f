# Walk forward at 0.2 m/s for 20 s (in process, shipped walk: 3.40 m, 0.182-0.184 m/s after the ramp).
name: forward_0p2
description: stand 1 s, walk forward 0.2 m/s for 20 s, stop, stand 2 s
duration_s: 23.0
timeline:
  - {t_s: 1.0, cmd_vel: {vx_mps: 0.2}}
  - {t_s: 21.0, stop: true}
