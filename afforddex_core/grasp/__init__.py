"""Grasps: type conversions (and, later, generation and optimisation)."""
