"""The VT-Bridge residual adapter: model, normalisation, training and checkpoints."""
