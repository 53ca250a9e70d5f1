"""The study's trainings: the embedded backbone, the chunk refiner and the PRIVILEGED adapter,
their models and checkpoints."""
