"""Where jobs run: here, a local process pool or Ray tasks (see :mod:`core.executors.base`)."""
