"""nao_logger: MCAP recording of the graph, the robot for 3D viewers, and the bag tools.

Modules: recorder (rosbag2/MCAP writer: one file per split, no rclpy), mcap_file (MCAP file complete after
every chunk), bag_meta (metadata.yaml and the embedded rosbag2 record as Jazzy writes them), logger_node
(the ``nao_logger`` node), stamps (bag time from CDR header stamps), topic_watch (missing-topic warnings),
robot_tf (/tf, /tf_static, /robot_description from /joint_states by our FK), foxglove_live (the
``nao_foxglove`` node), selection (topic globs), fields (field paths), bag_read (reading, series),
bag_info, export (CSV), units, plot, replay, analyze (numpy analyses), analyze_bag (thesis figures),
repair (reindex), merge (single-file copy), synthetic (test bags), testing (process helpers), bag_cli
(the ``nao_bag`` command).
"""
