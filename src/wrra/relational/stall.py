"""The stall guard: a behavior that left the situation as it was is not chosen again
at once (``SarsaConfig.stall_guard``, ``run_episodes(..., stall_guard=True)``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["unstalled"]


def unstalled(valid: Sequence[Any], situation: Any, before: Any, last: Any) -> Sequence[Any]:
    """``valid`` without ``last`` when the situation is ``before``, the one ``last``
    was chosen in (the behavior changed nothing); ``valid`` itself otherwise, or
    when ``last`` is the only valid behavior.

    >>> unstalled(["a", "b"], "s", "s", "a")
    ['b']
    >>> unstalled(["a", "b"], "t", "s", "a")
    ['a', 'b']
    >>> unstalled(["a"], "s", "s", "a")
    ['a']
    """
    if last is None or situation != before:
        return valid
    return [a for a in valid if a != last] or valid
