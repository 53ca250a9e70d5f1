"""Residual-target datasets for the adapter: what a set holds (config, choices), how it is
built from a LeRobot export, stored and read back, and the union of several sets."""
