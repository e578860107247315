"""Arm side of execution: inverse kinematics, grasp motion plans, collision checks."""
