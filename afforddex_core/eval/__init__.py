"""Evaluation metrics and runs: affordance IoU, penetration, hand chamfer, simulated holding."""
