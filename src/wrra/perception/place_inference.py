"""Place inference: the most likely room class for the objects seen in a place.

This is the product rule of the paper's section 2.1. Given detected objects
``o1..on`` (one entry per object instance, so two chairs count twice) and a uniform
room prior, ``P(r | o1..on) ∝ Π_i P(r | o_i)``; the believed room is the argmax.
The knowledge base computes the posterior
(``kb.room_posterior(classes, prior="uniform")``); this module only decides when to
ask, remembers the answers and breaks ties.

Ties in the argmax go to the room class that sorts first, so the belief never
depends on dictionary order. A place with no objects has no belief: its room is
``None`` and its posterior is empty (the situation then says ``inUnknownRoom()``).

>>> class TwoRooms:
...     rooms = ("Kitchen", "LivingRoom")
...     def room_posterior(self, objects, prior="uniform"):
...         k = 0.9 ** objects.count("Oven") * 0.1 ** objects.count("Sofa")
...         s = 0.1 ** objects.count("Oven") * 0.9 ** objects.count("Sofa")
...         return {"Kitchen": k / (k + s), "LivingRoom": s / (k + s)}
>>> PlaceInference(TwoRooms()).infer(["Sofa", "Sofa", "Oven"]).room
'LivingRoom'
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

__all__ = ["PlaceBelief", "PlaceInference", "RoomKB", "most_likely_room"]


@runtime_checkable
class RoomKB(Protocol):
    """What perception needs from a knowledge base (``wrra.kb.OmicsKB`` has it)."""

    @property
    def rooms(self) -> Sequence[str]:
        """The room classes the knowledge base knows, e.g. ``"Kitchen"``."""
        ...

    def room_posterior(self, objects: Sequence[str], prior: str = "uniform") -> Mapping[str, float]:
        """``P(room | objects)`` for every room class."""
        ...


@dataclass(frozen=True, slots=True)
class PlaceBelief:
    """The believed room class of a place and the posterior it comes from.

    Attributes:
        room: The argmax room class, or ``None`` when no object has been seen.
        posterior: ``(room class, probability)`` pairs sorted by room class.
    """

    room: str | None
    posterior: tuple[tuple[str, float], ...] = ()

    @property
    def is_known(self) -> bool:
        return self.room is not None

    def as_dict(self) -> dict[str, float]:
        """The posterior as a fresh dict (empty when the room is unknown)."""
        return dict(self.posterior)

    def probability(self, room_class: str) -> float:
        """The posterior probability of ``room_class`` (0 when absent)."""
        for name, p in self.posterior:
            if name == room_class:
                return p
        return 0.0


UNKNOWN_PLACE = PlaceBelief(None, ())


def most_likely_room(posterior: Mapping[str, float]) -> str:
    """The argmax of a posterior; ties go to the room class that sorts first.

    >>> most_likely_room({"Kitchen": 0.4, "Bathroom": 0.4, "Hall": 0.2})
    'Bathroom'
    """
    if not posterior:
        raise ValueError("an empty posterior has no most likely room")
    return min(posterior, key=lambda room: (-posterior[room], room))


class PlaceInference:
    """Asks the knowledge base for room posteriors and memoizes them.

    The product rule depends only on the multiset of object classes, so answers are
    memoized by the sorted tuple of classes and shared between places and episodes.

    Args:
        kb: Anything with ``rooms`` and ``room_posterior(objects, prior=...)``.
        prior: Passed to ``kb.room_posterior``; the paper's rule is ``"uniform"``.
        cache_size: Memoized posteriors kept before the memo is cleared.
    """

    def __init__(self, kb: RoomKB, prior: str = "uniform", cache_size: int = 4096) -> None:
        if cache_size < 1:
            raise ValueError(f"cache_size must be at least 1, got {cache_size}")
        self.kb = kb
        self.prior = prior
        self._cache_size = cache_size
        self._memo: dict[tuple[str, ...], PlaceBelief] = {}

    def infer(self, object_classes: Iterable[str]) -> PlaceBelief:
        """The belief for objects of these classes (one entry per object instance)."""
        key = tuple(sorted(object_classes))
        belief = self._memo.get(key)
        if belief is not None:
            return belief
        if not key:
            return UNKNOWN_PLACE
        raw = self.kb.room_posterior(list(key), prior=self.prior)
        posterior = tuple(sorted((str(r), float(p)) for r, p in raw.items()))
        belief = PlaceBelief(most_likely_room(dict(posterior)), posterior)
        if len(self._memo) >= self._cache_size:
            self._memo.clear()
        self._memo[key] = belief
        return belief
