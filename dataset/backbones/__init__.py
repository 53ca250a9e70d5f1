"""Backbone implementations and the registry of backbone specs (``KIND:ARGUMENT``)."""
