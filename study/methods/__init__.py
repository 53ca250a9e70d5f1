"""The study's methods: the policies a trial runs besides the adapter's own."""
