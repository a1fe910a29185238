"""Choosable abstractions φ: renaming classes, or existential patterns with capped counts.

An abstraction is φ (ground situation → abstract situation) with its abstract
behaviors and grounding; learners and abstract policies take one by name
(``SarsaConfig.abstraction``, the ``"abstraction"`` of a policy file's metadata).

- ``"renaming"`` (:data:`RENAMING`, the default): :func:`~wrra.relational.abstraction.abstract`.
  Two situations share σ exactly when one is a renaming of the other, so a room with
  two unvisited doors in view and a room with three have different σ.
- ``"existential"`` (``CappedCounts(1)``) and ``"capped2"`` (``CappedCounts(2)``):
  in a situation whose atoms have at most one argument, terms that occur in the same
  predicates are interchangeable; of each such class only the first ``cap`` terms
  (by name) are kept before renaming. With ``cap = 1`` σ says which kinds of terms
  exist (the paper's rules are such patterns: "some unvisited door is in view"),
  with ``cap = 2`` also whether there is one or several. So what is learned with two
  doors in view applies with nine.

Both keep φ's invariance under renaming (the kept terms are chosen by colour, and
all terms of one colour are interchangeable), and grounding stays sound: a variable
of σ stands for its kept term, and grounds to every term of that term's class.

>>> s = Situation.parse("room(r) ∧ fresh(d1) ∧ fresh(d2) ∧ fresh(d3) ∧ used(d4)")
>>> print(RENAMING.abstract(s))
fresh(X) ∧ fresh(Y) ∧ fresh(Z) ∧ room(U) ∧ used(V)
>>> print(EXISTENTIAL.abstract(s))
fresh(X) ∧ room(Y) ∧ used(Z)
>>> alpha = EXISTENTIAL.abstract_behavior(Atom.parse("open(d3)"), s)
>>> alpha, [str(a) for a in EXISTENTIAL.grounding(alpha, s)]
(Atom.parse('open(X)'), ['open(d1)', 'open(d2)', 'open(d3)'])
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

from wrra.relational import abstraction as renaming
from wrra.relational.abstraction import AbstractionError
from wrra.relational.logic import Atom, Situation, is_variable

__all__ = [
    "ABSTRACTIONS",
    "EXISTENTIAL",
    "RENAMING",
    "Abstraction",
    "CappedCounts",
    "Renaming",
    "get_abstraction",
]


class Abstraction(Protocol):
    """φ, abstract behaviors and grounding, as :mod:`wrra.relational.abstraction`."""

    name: str

    def abstract(self, situation: Situation) -> Situation: ...

    def abstract_behavior(self, behavior: Atom, situation: Situation) -> Atom: ...

    def grounding(self, abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]: ...


@dataclass(frozen=True)
class Renaming:
    """φ up to renaming of terms (:func:`~wrra.relational.abstraction.abstract`)."""

    name: str = "renaming"

    def abstract(self, situation: Situation) -> Situation:
        return renaming.abstract(situation)

    def abstract_behavior(self, behavior: Atom, situation: Situation) -> Atom:
        return renaming.abstract_behavior(behavior, situation)

    def grounding(self, abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
        return renaming.grounding(abstract_behavior, situation)


@lru_cache(maxsize=8192)
def _capped(
    situation: Situation, cap: int
) -> tuple[Situation, dict[str, str], dict[str, tuple[str, ...]]]:
    """(the situation with at most ``cap`` terms per colour, term -> kept term standing
    for it, kept term -> every term of its class)."""
    if any(a.arity > 1 for a in situation.atoms):
        raise AbstractionError(
            f"capped counts need atoms of at most one argument; {situation} has more"
        )
    colours: dict[str, set[str]] = {}
    for atom in situation.atoms:
        for term in atom.args:
            colours.setdefault(term, set()).add(atom.predicate)
    classes: dict[frozenset[str], list[str]] = {}
    for term in sorted(colours):
        classes.setdefault(frozenset(colours[term]), []).append(term)
    stands_for: dict[str, str] = {}
    members: dict[str, tuple[str, ...]] = {}
    for terms in classes.values():
        kept = terms[:cap]
        for term in terms:
            stands_for[term] = term if term in kept else kept[0]
        for term in kept:
            members[term] = tuple(terms)
    atoms = frozenset(a for a in situation.atoms if not a.args or a.args[0] in members)
    return Situation(atoms), stands_for, members


@dataclass(frozen=True)
class CappedCounts:
    """φ over a situation reduced to at most ``cap`` terms of each colour.

    Args:
        cap: terms kept per class of interchangeable terms; 1 gives existential
            patterns.
        name: the name files and configs use.

    Raises:
        AbstractionError: (on use) a situation with an atom of several arguments.
    """

    cap: int = 1
    name: str = "existential"

    def __post_init__(self) -> None:
        if self.cap < 1:
            raise ValueError(f"CappedCounts: cap must be >= 1, got {self.cap}")

    def abstract(self, situation: Situation) -> Situation:
        return renaming.abstract(_capped(situation, self.cap)[0])

    def abstract_behavior(self, behavior: Atom, situation: Situation) -> Atom:
        capped, stands_for, _ = _capped(situation, self.cap)
        return renaming.abstract_behavior(behavior.substitute(stands_for), capped)

    def grounding(self, abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
        capped, _, members = _capped(situation, self.cap)
        found: set[Atom] = set()
        for kept in renaming.grounding(abstract_behavior, capped):
            options = [members.get(a, (a,)) if not is_variable(a) else (a,) for a in kept.args]
            for args in itertools.product(*options):
                if len(set(args)) == len(args) or len(set(kept.args)) < len(kept.args):
                    found.add(Atom(kept.predicate, args))
        return tuple(sorted(found, key=str))


RENAMING = Renaming()
EXISTENTIAL = CappedCounts(1, "existential")

#: The abstractions by name.
ABSTRACTIONS: dict[str, Abstraction] = {
    a.name: a for a in (RENAMING, EXISTENTIAL, CappedCounts(2, "capped2"))
}


def get_abstraction(name: str) -> Abstraction:
    """The abstraction called ``name``.

    Raises:
        ValueError: an unknown name (the message lists the known ones).
    """
    try:
        return ABSTRACTIONS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown abstraction {name!r} (known: {', '.join(ABSTRACTIONS)})"
        ) from None
