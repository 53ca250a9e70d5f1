"""Inspect episodes: Rerun views and static matplotlib figures of the z-axis interaction profile."""
