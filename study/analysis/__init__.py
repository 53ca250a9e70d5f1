"""Reading results back: the report's tables, their statistics and the failure diagnosis."""
