"""Rotations and rigid transforms (numpy for descriptions, torch for learning)."""
