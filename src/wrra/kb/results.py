"""Values returned by knowledge-base queries."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

__all__ = ["Resolution", "RoomDistribution"]


@dataclass(frozen=True, slots=True)
class Resolution:
    """Which class answered a query for ``requested``.

    Attributes:
        requested: The class asked about (local name).
        used: The class whose facts were used: ``requested`` itself, or its nearest
            ancestor with facts.
        backed_off: True when ``used`` is an ancestor, not ``requested``.
    """

    requested: str
    used: str
    backed_off: bool = False

    def __str__(self) -> str:
        if self.backed_off:
            return f"{self.requested} (no facts; backed off to {self.used})"
        return self.requested


class RoomDistribution(Mapping[str, float]):
    """An immutable ``{room: probability}`` mapping that also says how it was answered.

    It behaves like a read-only dict in the knowledge base's room order (``kb.rooms``)
    and compares equal to a dict with the same items.

    Attributes:
        objects: The queried object classes, as given.
        resolutions: One :class:`Resolution` per queried object, in query order
            (worked out on first access: place inference rarely asks).
    """

    __slots__ = ("_objects", "_probs", "_resolutions", "_resolver")

    def __init__(
        self,
        probs: dict[str, float],
        objects: tuple[str, ...],
        resolver: Callable[[str], Resolution],
    ) -> None:
        self._probs = probs
        self._objects = objects
        self._resolver = resolver
        self._resolutions: tuple[Resolution, ...] | None = None

    @property
    def objects(self) -> tuple[str, ...]:
        return self._objects

    @property
    def resolutions(self) -> tuple[Resolution, ...]:
        if self._resolutions is None:
            self._resolutions = tuple(map(self._resolver, self._objects))
        return self._resolutions

    def __getitem__(self, room: str) -> float:
        return self._probs[room]

    def __iter__(self) -> Iterator[str]:
        return iter(self._probs)

    def __len__(self) -> int:
        return len(self._probs)

    def __contains__(self, room: object) -> bool:
        return room in self._probs

    def __repr__(self) -> str:
        return f"RoomDistribution({self._probs!r})"

    @property
    def most_likely(self) -> str:
        """The most probable room; ties go to the room listed first (``kb.rooms``)."""
        probs = self._probs
        return max(probs, key=probs.__getitem__)

    @property
    def backed_off(self) -> bool:
        """True when any queried object was answered by an ancestor class."""
        return any(r.backed_off for r in self.resolutions)

    def as_dict(self) -> dict[str, float]:
        """A fresh plain dict of the probabilities."""
        return dict(self._probs)
