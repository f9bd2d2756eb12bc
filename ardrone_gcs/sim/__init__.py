"""The simulated AR.Drone 1.0: dynamics, firmware, sensors, camera, server."""
