"""Simulated platforms: plants, planning models, costs and progress metrics."""
