"""MuJoCo: the physical twin of Gen3 + LEAP, primitive objects, grasp hold tests."""
