"""``vtb gallery``: a static page with one card per episode (no server needed)."""
