"""Values returned by knowledge-base queries."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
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
    and compares equal to a dict with the same items. Probabilities are stored as
    scores times one normalising factor, so building one costs no per-room work.

    Attributes:
        objects: The queried object classes, as given.
        resolutions: One :class:`Resolution` per queried object, in query order
            (worked out on first access).
    """

    __slots__ = ("_index", "_objects", "_resolutions", "_resolver", "_rooms", "_scale", "_scores")

    def __init__(
        self,
        rooms: tuple[str, ...],
        index: Mapping[str, int],
        scores: Sequence[float],
        scale: float,
        objects: tuple[str, ...],
        resolver: Callable[[str], Resolution],
    ) -> None:
        self._rooms = rooms
        self._index = index
        self._scores = scores
        self._scale = scale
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
        return self._scores[self._index[room]] * self._scale

    def __iter__(self) -> Iterator[str]:
        return iter(self._rooms)

    def __len__(self) -> int:
        return len(self._rooms)

    def __contains__(self, room: object) -> bool:
        return room in self._index

    def __repr__(self) -> str:
        return f"RoomDistribution({self.as_dict()!r})"

    def probabilities(self) -> list[float]:
        """The probabilities in room order."""
        scale = self._scale
        return [s * scale for s in self._scores]

    @property
    def most_likely(self) -> str:
        """The most probable room; ties go to the room listed first (``kb.rooms``)."""
        scores = self._scores
        return self._rooms[max(range(len(scores)), key=scores.__getitem__)]

    @property
    def backed_off(self) -> bool:
        """True when any queried object was answered by an ancestor class."""
        return any(r.backed_off for r in self.resolutions)

    def as_dict(self) -> dict[str, float]:
        """A fresh plain dict of the probabilities."""
        return dict(zip(self._rooms, self.probabilities(), strict=True))
