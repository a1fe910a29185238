"""The object-class hierarchy (``rdfs:subClassOf``) used to back off unknown classes.

A detected class without facts (``GasStove``) is answered by its nearest ancestor
that has facts (``Stove``). "Nearest" is breadth-first over superclasses; when
several ancestors at the same distance have facts, the one that sorts first wins,
so the answer never depends on file order.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from types import MappingProxyType

__all__ = ["ClassHierarchy"]


class ClassHierarchy:
    """Direct superclasses of each class, read from ``(sub, super)`` pairs."""

    __slots__ = ("_parents",)

    def __init__(self, pairs: Iterable[tuple[str, str]] = ()) -> None:
        parents: dict[str, set[str]] = {}
        for sub, sup in pairs:
            if sub != sup:
                parents.setdefault(sub, set()).add(sup)
                parents.setdefault(sup, set())
        self._parents = MappingProxyType({k: tuple(sorted(v)) for k, v in sorted(parents.items())})

    def __getstate__(self) -> dict:
        return {"_parents": dict(self._parents)}

    def __setstate__(self, state: dict) -> None:
        self._parents = MappingProxyType(state["_parents"])

    @property
    def classes(self) -> tuple[str, ...]:
        """Every class named in the hierarchy, sorted."""
        return tuple(self._parents)

    def __contains__(self, cls: object) -> bool:
        return cls in self._parents

    def __len__(self) -> int:
        return len(self._parents)

    def parents(self, cls: str) -> tuple[str, ...]:
        """The direct superclasses of ``cls`` (empty for a root or an unknown class)."""
        return self._parents.get(cls, ())

    def ancestors(self, cls: str) -> tuple[str, ...]:
        """All superclasses, nearest first (breadth-first, ties sorted); cycles are safe."""
        seen = {cls}
        order: list[str] = []
        level = [cls]
        while level:
            nxt = sorted({p for c in level for p in self.parents(c)} - seen)
            seen.update(nxt)
            order.extend(nxt)
            level = nxt
        return tuple(order)

    def nearest(self, cls: str, has_facts: Callable[[str], bool]) -> str | None:
        """The nearest ancestor of ``cls`` for which ``has_facts`` holds, or ``None``."""
        for ancestor in self.ancestors(cls):
            if has_facts(ancestor):
                return ancestor
        return None
