"""wrra: semantic robot navigation with relational reinforcement learning.

Importing wrra is light: it registers the Gymnasium ids (by entry-point string, so
pymunk is only imported when an env is made) and imports neither torch, pgmpy's
inference stack, stable-baselines3 nor pygame.
"""

from __future__ import annotations

__version__ = "0.1.0"

# The navigation vocabulary declares the order its situations print in; import it
# first, so that every process that builds situations uses that order.
from wrra import navigation as _navigation  # noqa: F401
from wrra.envs.registration import register_envs as _register_envs

_register_envs()

__all__ = ["__version__"]
