"""ardrone-gcs: a ground-control station, autopilot and simulator for the Parrot AR.Drone 1.0."""

__version__ = "0.1.0"
