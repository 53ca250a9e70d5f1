"""The correction loop: policy rollouts under shared control, and DAgger rounds."""
