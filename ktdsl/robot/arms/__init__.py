"""Robot profiles: each arm's MJCF, joint names, home pose, limits, gripper, TCP frame and impedance gains."""
