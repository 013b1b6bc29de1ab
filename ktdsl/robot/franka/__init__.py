"""A real Franka (Panda or FR3) as a Robot Manager: franky-control's connection, object pose sources, recording."""
