"""Interning: situations and behaviors as small ints, with φ computed once.

A tabular learner touches the same few situations thousands of times. The
:class:`Interner` gives each ground situation, ground behavior, abstract situation
and abstract behavior a small int the first time it is seen, and caches, for each
(situation, valid behaviors) pair, a :class:`Choices` record holding everything a
SARSA step needs: the ids, the packed Q-table keys of both levels and the grouping
of ground behaviors under their abstract behavior. After the first visit a step
costs two dict lookups instead of hashing frozensets of atoms.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from wrra.relational.abstraction import abstract, abstract_behavior
from wrra.relational.logic import Atom, Situation

__all__ = ["KEY_SHIFT", "Choices", "Interner", "pack"]

#: Q tables are dicts keyed by ``situation_id << KEY_SHIFT | behavior_id``.
KEY_SHIFT = 24


def pack(situation_id: int, behavior_id: int) -> int:
    """The Q-table key of a (situation, behavior) id pair."""
    return situation_id << KEY_SHIFT | behavior_id


@dataclass(frozen=True, slots=True)
class Choices:
    """What the learner needs about one ground situation and its valid behaviors.

    Attributes:
        index: id of this record (unique within its interner).
        situation_id: id of the ground situation s.
        abstract_id: id of σ = φ(s).
        behaviors: the valid ground behaviors, sorted by str.
        keys: Q_g keys of (s, a) for each valid behavior.
        abstract_behaviors: the valid abstract behaviors (those with a valid
            grounding), sorted by str.
        abstract_keys: Q_ab keys of (σ, α) for each valid abstract behavior.
        abstract_of: for each valid behavior, the position of its abstract behavior.
        groups: for each valid abstract behavior, the positions of its groundings.
    """

    index: int
    situation_id: int
    abstract_id: int
    behaviors: tuple[Atom, ...]
    keys: tuple[int, ...]
    abstract_behaviors: tuple[Atom, ...]
    abstract_keys: tuple[int, ...]
    abstract_of: tuple[int, ...]
    groups: tuple[tuple[int, ...], ...]


class _Table:
    """A value <-> int table."""

    __slots__ = ("ids", "values")

    def __init__(self) -> None:
        self.ids: dict[object, int] = {}
        self.values: list[object] = []

    def id(self, value: object) -> int:
        found = self.ids.get(value)
        if found is None:
            found = self.ids[value] = len(self.values)
            self.values.append(value)
        return found

    def __len__(self) -> int:
        return len(self.values)


class Interner:
    """Ids for ground and abstract situations and behaviors, and cached φ.

    Ground and abstract values have separate id spaces. ``choices`` is the hot
    path; the other methods are for inspection and for exporting tables.
    """

    def __init__(self) -> None:
        self._situations = _Table()
        self._behaviors = _Table()
        self._abstract_situations = _Table()
        self._abstract_behaviors = _Table()
        self._sigma_of: list[int] = []
        # atoms of a situation -> [(valid behaviors as given, Choices)], usually one.
        # Keyed by the frozenset: its hash is cached in C, a Situation's is not.
        self._choices: dict[frozenset[Atom], list[tuple[Sequence[Atom], Choices]]] = {}
        self._n_choices = 0

    # ids ------------------------------------------------------------------
    def situation_id(self, situation: Situation) -> int:
        sid = self._situations.id(situation)
        if sid == len(self._sigma_of):
            self._sigma_of.append(self._abstract_situations.id(abstract(situation)))
        return sid

    def behavior_id(self, behavior: Atom) -> int:
        return self._behaviors.id(behavior)

    def abstract_situation_id(self, sigma: Situation) -> int:
        """Id of an abstract situation (given canonically, as φ returns it)."""
        return self._abstract_situations.id(sigma)

    def abstract_behavior_id(self, alpha: Atom) -> int:
        return self._abstract_behaviors.id(alpha)

    def abstract_of(self, situation_id: int) -> int:
        """Id of φ(s) for the ground situation with id ``situation_id``."""
        return self._sigma_of[situation_id]

    def find(self, kind: str, value: object) -> int | None:
        """The id of ``value`` if interned, without interning it.

        ``kind`` is ``"situation"``, ``"behavior"``, ``"abstract_situation"`` or
        ``"abstract_behavior"``.
        """
        table = {
            "situation": self._situations,
            "behavior": self._behaviors,
            "abstract_situation": self._abstract_situations,
            "abstract_behavior": self._abstract_behaviors,
        }[kind]
        return table.ids.get(value)

    def all_choices(self) -> list[Choices]:
        """Every cached :class:`Choices`, in creation order."""
        found = [c for entries in self._choices.values() for _, c in entries]
        return sorted(found, key=lambda c: c.index)

    # values ---------------------------------------------------------------
    def situation(self, situation_id: int) -> Situation:
        return self._situations.values[situation_id]  # type: ignore[return-value]

    def behavior(self, behavior_id: int) -> Atom:
        return self._behaviors.values[behavior_id]  # type: ignore[return-value]

    def abstract_situation(self, abstract_id: int) -> Situation:
        return self._abstract_situations.values[abstract_id]  # type: ignore[return-value]

    def abstract_behavior(self, abstract_behavior_id: int) -> Atom:
        return self._abstract_behaviors.values[abstract_behavior_id]  # type: ignore[return-value]

    def unpack(self, key: int) -> tuple[int, int]:
        """(situation id, behavior id) of a Q-table key."""
        return key >> KEY_SHIFT, key & ((1 << KEY_SHIFT) - 1)

    @property
    def sizes(self) -> dict[str, int]:
        """How many values of each kind were interned."""
        return {
            "situations": len(self._situations),
            "behaviors": len(self._behaviors),
            "abstract_situations": len(self._abstract_situations),
            "abstract_behaviors": len(self._abstract_behaviors),
        }

    # the hot path ---------------------------------------------------------
    def choices(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Choices:
        """The cached :class:`Choices` of ``situation`` with these valid behaviors.

        Raises:
            TypeError: ``situation`` is not a Situation or a behavior not an Atom.
        """
        try:
            entries = self._choices.get(situation.atoms)
        except AttributeError:
            entries = None
        if entries is not None:
            for seen, found in entries:
                if seen is valid_behaviors or seen == valid_behaviors:
                    return found
        return self._new_choices(situation, valid_behaviors)

    def _new_choices(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Choices:
        if not isinstance(situation, Situation):
            raise TypeError(f"expected a Situation, got {type(situation).__name__}")
        for b in valid_behaviors:
            if not isinstance(b, Atom):
                raise TypeError(f"valid behaviors are Atoms, got {b!r} in {situation}")
        sid = self.situation_id(situation)
        sigma = self._sigma_of[sid]
        behaviors = tuple(sorted(set(valid_behaviors), key=str))
        alphas = [abstract_behavior(b, situation) for b in behaviors]
        distinct = sorted(set(alphas), key=str)
        position = {a: i for i, a in enumerate(distinct)}
        groups: list[list[int]] = [[] for _ in distinct]
        for i, a in enumerate(alphas):
            groups[position[a]].append(i)
        record = Choices(
            index=self._n_choices,
            situation_id=sid,
            abstract_id=sigma,
            behaviors=behaviors,
            keys=tuple(pack(sid, self.behavior_id(b)) for b in behaviors),
            abstract_behaviors=tuple(distinct),
            abstract_keys=tuple(pack(sigma, self.abstract_behavior_id(a)) for a in distinct),
            abstract_of=tuple(position[a] for a in alphas),
            groups=tuple(tuple(g) for g in groups),
        )
        self._n_choices += 1
        # A copy of the same type: a list the env mutates later must not match, and
        # list == tuple is never true.
        kept = valid_behaviors if isinstance(valid_behaviors, tuple) else list(valid_behaviors)
        self._choices.setdefault(situation.atoms, []).append((kept, record))
        return record
