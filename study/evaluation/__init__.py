"""Closed-loop evaluation: trials of a method on the follower and their results."""
