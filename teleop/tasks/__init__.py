"""The four contact-rich tasks of the paper, each a scene, a variation and detectors."""
