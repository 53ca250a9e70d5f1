"""The study that tests VT-Bridge: embedded backbone, baselines, bounds, evaluation, the
benchmark driver, the report and the diagnosis. It imports ``adapter``; never the reverse."""
