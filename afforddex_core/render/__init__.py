"""Headless PNG rendering of clouds, affordance heatmaps and posed hands."""
