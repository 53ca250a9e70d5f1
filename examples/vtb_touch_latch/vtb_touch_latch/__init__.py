"""The touch-latch box: a worked example of a task built only through ``teleop.tasks.api``."""
