"""Real-time position: camera model, position calculator, current data."""
