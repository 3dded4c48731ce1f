"""The rclpy nodes of the walking graph (thin: messages, parameters and timers to core calls)
and their ROS helpers. Each node module has `main(args=None)`; they are console scripts.
"""
