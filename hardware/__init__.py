"""The FR3 behind the same Env API as the simulator."""
