"""Disturbed demonstrations: seeded, bounded offsets between the leader and the follower."""
