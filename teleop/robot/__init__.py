"""The follower arm and the leader: impedance control, the force observer, safety reflexes,
the Panda model and its rigid-body kernels, and the ground truth used to validate them."""
