# Defaults of the real-robot bridges (lola_bridge: NAO V6 / LoLA; naoqi_bridge: NAO V3.3..V5 /
# NAOqi DCM). ROS parameters of the same names override them. Units in the key names.

common:
  stamp_source: receive        # 'receive': node clock when the sample arrived (robot time on the
                               # robot); 'cycle': cycle count x cycle_s (fakes faster/slower than real time)
  publish_clock: false         # publish /clock = the stamps (only for use_sim_time controllers on a fake)
  dry_run: false               # read sensors and publish, never command the motors
  gyro_axes: 3                 # V6 and V4+ report 3 gyro axes (V3.3: 2)

lola:
  socket_path: /tmp/robocup
  cycle_s: 0.012               # LoLA cycle (83 Hz); the controller runs at this cycle
  answer_wait_s: 0.006         # longest wall wait for the controller's answer before LoLA gets its packet
  read_timeout_s: 0.5          # no sensor packet within this -> link lost
  reconnect: true              # after a lost link connect again (a new connection ramps up again)
  reconnect_period_s: 1.0
  reconnect_timeout_s: 10.0    # without LoLA this long -> exit code 1

naoqi:
  url: tcp://nao.local:9559    # the robot's NAOqi (tcp://<robot>:9559)
  cycle_s: 0.01                # DCM cycle (10 ms, V3.3..V5)
  poll_period_s: 0.01          # ALMemory getListData period (wall; the sample rate the link allows)
  command_lead_s: 0.02         # timed commands stamped at "now" are sent this far ahead (link latency)
  answer_wait_s: 0.006
  connect_timeout_s: 5.0       # qi connect / service lookup
  reconnect: true
  reconnect_period_s: 1.0
  reconnect_timeout_s: 10.0

safety:
  ramp_up_s: 1.0               # full 0 -> 1 stiffness ramp on start / re-arm [s]
  ramp_down_s: 1.0             # full 1 -> 0 ramp on stop, SIGINT/SIGTERM, controller silence [s]
  fall_ramp_down_s: 0.2        # 1 -> 0 after a detected fall [s]
  silence_s: 0.1               # controller silence before holding the posture [s]
  hold_s: 0.5                  # hold this long, then ramp down [s]
  fall_angle_rad: 0.8727       # torso tilt about x or y beyond 50 deg = fallen
  start_stiffness: 1.0         # target of the start ramp until the controller commands stiffness
