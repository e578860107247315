"""Tabletop scenes rebuilt from the release: placement, cameras, clouds, labels."""
