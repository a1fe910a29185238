"""Choosable abstractions φ: renaming classes, or role classes.

An abstraction is φ (ground situation → abstract situation) with its abstract
behaviors and grounding; learners and abstract policies take one by name
(``SarsaConfig.abstraction``, the ``"abstraction"`` of a policy file's metadata).

- ``"renaming"`` (:data:`RENAMING`): :func:`~wrra.relational.abstraction.abstract`.
  Two situations share σ exactly when one is a renaming of the other, so a room with
  two unvisited doors in view and a room with three have different σ.
- ``"roles"`` (:data:`ROLES`, the learner's default): :mod:`wrra.relational.roles`.
  Terms that play the same role (occur in the same predicates, refined through the
  atoms they share) become one variable, so σ says which kinds of terms exist, as
  the paper's rules read ("some unvisited door is in view"), and what is learned
  with two doors in view applies with nine.

Both keep φ's invariance under renaming, and grounding stays sound: a variable of
σ grounds to every term of the class it stands for, each of which abstracts back.

>>> s = Situation.parse("room(r) ∧ fresh(d1) ∧ fresh(d2) ∧ fresh(d3) ∧ used(d4)")
>>> print(RENAMING.abstract(s))
fresh(X) ∧ fresh(Y) ∧ fresh(Z) ∧ room(U) ∧ used(V)
>>> print(ROLES.abstract(s))
fresh(X) ∧ room(Y) ∧ used(Z)
>>> alpha = ROLES.abstract_behavior(Atom.parse("open(d3)"), s)
>>> alpha, [str(a) for a in ROLES.grounding(alpha, s)]
(Atom.parse('open(X)'), ['open(d1)', 'open(d2)', 'open(d3)'])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from wrra.relational import abstraction as renaming
from wrra.relational import roles
from wrra.relational.logic import Atom, Situation

__all__ = [
    "ABSTRACTIONS",
    "RENAMING",
    "ROLES",
    "Abstraction",
    "Renaming",
    "Roles",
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


@dataclass(frozen=True)
class Roles:
    """φ over role classes (:func:`~wrra.relational.roles.abstract_roles`)."""

    name: str = "roles"

    def abstract(self, situation: Situation) -> Situation:
        return roles.abstract_roles(situation)

    def abstract_behavior(self, behavior: Atom, situation: Situation) -> Atom:
        return roles.abstract_behavior_roles(behavior, situation)

    def grounding(self, abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
        return roles.grounding_roles(abstract_behavior, situation)


RENAMING = Renaming()
ROLES = Roles()

#: The abstractions by name.
ABSTRACTIONS: dict[str, Abstraction] = {a.name: a for a in (RENAMING, ROLES)}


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
