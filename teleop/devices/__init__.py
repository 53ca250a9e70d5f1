"""Input devices a person drives the leader's hand with: one file per device, one interface.

Nothing here imports a device library at module load: each device imports its own (pygame,
pyspacemouse) when it is opened, so a missing one is a one-line refusal, not a crash.
"""
