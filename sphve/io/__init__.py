"""Output writers (H5MD particle trajectories)."""
