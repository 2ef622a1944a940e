"""pytest configuration: headless plotting for tests and doctests."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
