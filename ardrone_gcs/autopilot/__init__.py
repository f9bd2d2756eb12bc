"""The autopilot: DiaSpec specification, its runtime, contexts and controller."""
