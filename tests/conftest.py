"""Shared test set-up: headless rendering, no hypothesis database in the tree."""

from __future__ import annotations

import os

# Human rendering (pygame) must work on machines without a display.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import settings

settings.register_profile("wrra", database=None, deadline=None)
settings.load_profile("wrra")
