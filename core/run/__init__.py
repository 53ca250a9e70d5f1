"""What a training or evaluation run keeps on disk: whole files, resumable runs, status."""
