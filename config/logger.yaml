# Defaults of the nao_logger node (ROS parameters of the same names override them).
output_dir: bags                # parent of the bag directories (relative = to the working directory)
topics: ['*']                   # globs of topics to record (fnmatch; '*' matches '/' too)
exclude: ['/parameter_events']  # globs never recorded
autostart: true                 # start recording when the node starts
flush_period_s: 1.0             # the open MCAP chunk is written (with a fresh summary) at least this often:
                                # the most a SIGKILL can lose [s, wall time]
max_bag_size_mb: 0.0            # start a new MCAP file in the bag after this many MB (0 = never, as rosbag2) [MB]
max_bag_duration_s: 0.0         # ... or after this much bag time (0 = never, as rosbag2) [s]
chunk_size_kb: 1024.0           # close a chunk earlier when it holds this much uncompressed data [KiB]
discovery_period_s: 0.5         # how often new topics are looked for (steady clock) [s]
expected_topics: ['/clock', '/joint_states', '/imu', '/fsr', '/sim/ground_truth/torso']
                                # with topics ['*']: warn if one of these (the bridge's) is not seen in time
topic_timeout_s: 5.0            # warn when a requested/expected topic has no publisher after this [s, steady]
subscription_depth: 1000        # KEEP_LAST depth of every recording subscription
max_queue_messages: 1000000     # writer queue limit; beyond it messages are dropped and counted
max_queue_mb: 256.0             # ... and limit of the queued message bytes (memory stays bounded) [MB]
diagnostics_period_s: 1.0       # /diagnostics status of the recorder this often [s, steady clock]
max_held_messages: 100000       # messages held while the sim clock is still 0 (oldest dropped beyond) [1]
compress: true                  # zstd chunk compression inside the MCAP files
bag_prefix: nao_                # bag directory = <prefix><UTC start time>
stamp_source: header            # bag time = header stamp where the message has one, else the node clock ('receive': always)
max_stamp_offset_s: 3600.0      # header stamps further than this from the node clock are ignored [s]
                                # (scheduled requests are stamped ahead; other time bases are told apart anyway)
receive_mode: poll              # 'poll': a thread takes the messages of all subscriptions every poll_period_s
                                # (cheapest); 'executor': one rclpy callback per message
poll_period_s: 0.005            # [s]
robot_tf: true                  # record /tf, /tf_static (tf2_msgs/TFMessage) and /robot_description (URDF)
                                # computed from /joint_states, /odom and /sim/ground_truth/torso
robot_tf_period_s: 0.02         # at most one /tf per this much bag time [s]
