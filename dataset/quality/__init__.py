"""Per-episode quality of contact demonstrations: metrics, outlier flags and curation filters
(``vtb inspect``, ``vtb export --where/--exclude``)."""
