"""Ground tools of the GEO station-keeping project (run with the project's .venv)."""
