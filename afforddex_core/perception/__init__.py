"""Perception: camera frames, depth to points, multi-view fusion, virtual RGB-D cameras, bags."""
