# `make demo`: stand 2 s, walk forward at 0.3 m/s for 20 s with a lateral push at 12 s,
# stop, stand 3 s. Sim defaults (config/sim.yaml): lockstep, dead time 40 ms, sensor noise on.
# Push 0.7 N s at 0.3 m/s: survived at all 20 push times 12.000..12.285 s in the in-process
# loop (seed 0, bench/walk_push.py --modes 0.3 --directions left --f0 7 --fmax 7 --iters 0);
# through the graph 5.71 m in the 20 s (0.278 m/s mean with the ramp), no fall.
name: demo
description: stand 2 s, walk forward 0.3 m/s for 20 s, lateral push 7 N x 0.1 s (0.7 N s) at 12 s, stop, stand 3 s
duration_s: 25.0
clock_mode: lockstep
survive_window_s: 3.0
timeline:
  - {t_s: 2.0, cmd_vel: {vx_mps: 0.3, vy_mps: 0.0, wz_radps: 0.0}}
  - {t_s: 12.0, push: {force_N: 7.0, duration_s: 0.1, direction: lateral_left, body: base_link}}
  - {t_s: 22.0, stop: true}
