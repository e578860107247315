"""Affordance Flow Matching: per-point affordance maps from a scene cloud, a sentence and a direction."""
