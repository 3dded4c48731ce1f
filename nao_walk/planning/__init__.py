"""Goal walking without ROS: Dubins and legged-robot plans, sampled paths, a path follower.

- :mod:`.pose2d`: planar poses and angle wrapping;
- :mod:`.segments`: the motion primitives a plan is made of (arc, straight, turn in place,
  omnidirectional shift) with analytic end poses and sampling;
- :mod:`.dubins`: the six Dubins words (RSL, RSR, LSR, LSL, RLR, LRL) for one turning radius;
- :mod:`.legged_plan`: Dubins paths against turn-in-place and side-step plans, compared by time;
- :mod:`.sampled_path`: a plan as pose samples with progress look-ups;
- :mod:`.path_follower`: pure pursuit on the samples, heading control near the goal, arrival.
"""
