"""Role abstraction: constants that play the same role become one variable.

The renaming abstraction of :mod:`wrra.relational.abstraction` keeps one variable
per constant, so a situation with three terms of one kind in view and the same
situation with one of them are different abstract situations: what is learned in
one does not reach the other, and a situation with more terms than any seen in
training is new ground. The paper's abstract situations are conjunctions whose
variables are existentially quantified (its rules read "some term with these
properties"), and that is the reading this module gives φ:

1. every term gets a colour: the SET of (predicate, arity, argument position) it
   occurs in;
2. colours are refined as in colour refinement, again with sets: a term's new
   colour adds the set of (predicate, position, colours of the atom's arguments)
   over its atoms, until the number of colours is stable;
3. the terms of one colour are a *role class*. The quotient situation replaces
   every term by the smallest member of its class (duplicate atoms merge), and
   ``abstract_roles(s)`` is the renaming abstraction of that quotient.

Sets instead of multisets are the point: how many terms share a role, or how
many atoms a term has of one kind, never changes a colour, so
``p(a) ∧ p(b) ∧ p(c)`` and ``p(a)`` have one abstract situation, ``p(X)``. Terms
that differ in any predicate (``p(a) ∧ q(a)`` against ``p(b)``) stay apart, so
whatever the situation says about one term but not another still separates them.
Nothing here knows any predicate: the classes come from the atoms alone.

Invariance under renaming holds because colours never look at names, and the
renaming abstraction of the quotient is itself invariant. Grounding is sound: an
abstract behavior grounds to every ground behavior whose arguments lie in the
classes its variables stand for, and each of those abstracts back to it.

>>> s = Situation.parse("room(hall) ∧ p(d1) ∧ p(d2) ∧ p(d3) ∧ q(d3)")
>>> str(abstract_roles(s))
'p(X) ∧ p(Y) ∧ q(Y) ∧ room(Z)'
>>> str(abstract_behavior_roles(Atom.parse("open(d2)"), s))
'open(X)'
>>> [str(a) for a in grounding_roles(Atom.parse("open(X)"), s)]
['open(d1)', 'open(d2)']
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache

from wrra.relational.abstraction import abstract, abstract_behavior, grounding
from wrra.relational.logic import Atom, Situation, on_order_change

__all__ = [
    "RoleView",
    "abstract_behavior_roles",
    "abstract_roles",
    "collapse",
    "grounding_roles",
    "role_classes",
]


@dataclass(frozen=True, slots=True)
class RoleView:
    """A situation seen through its role classes.

    Attributes:
        situation: the quotient: every term replaced by the smallest member of its
            class.
        classes: the role classes, each sorted, the tuple sorted.
        representative: (term, smallest member of its class) for every term,
            sorted by term.
    """

    situation: Situation
    classes: tuple[tuple[str, ...], ...]
    representative: tuple[tuple[str, str], ...]

    def members(self, term: str) -> tuple[str, ...]:
        """The class whose smallest member is ``term`` (just ``term`` otherwise)."""
        for cls in self.classes:
            if cls[0] == term:
                return cls
        return (term,)

    def behavior(self, behavior: Atom) -> Atom:
        """``behavior`` with its arguments replaced by their class representatives."""
        return behavior.substitute(dict(self.representative))


def _colours(situation: Situation) -> dict[str, object]:
    atoms = situation.sorted_atoms()
    terms = sorted({t for a in atoms for t in a.args})
    colour: dict[str, object] = {
        t: frozenset(
            (a.predicate, a.arity, pos) for a in atoms for pos, x in enumerate(a.args) if x == t
        )
        for t in terms
    }
    cells = len(set(colour.values()))
    while any(a.arity > 1 for a in atoms):
        refined = {
            t: (
                colour[t],
                frozenset(
                    (a.predicate, pos, tuple(colour[x] for x in a.args))
                    for a in atoms
                    for pos, x in enumerate(a.args)
                    if x == t
                ),
            )
            for t in terms
        }
        # Only equality of colours matters; small ints keep the next round cheap.
        rank = {c: i for i, c in enumerate(dict.fromkeys(refined.values()))}
        colour = {t: rank[c] for t, c in refined.items()}
        if len(rank) == cells:
            break
        cells = len(rank)
    return colour


def role_classes(situation: Situation) -> tuple[tuple[str, ...], ...]:
    """The terms of ``situation`` grouped by role (see the module docstring).

    >>> role_classes(Situation.parse("p(b) ∧ p(a) ∧ q(c)"))
    (('a', 'b'), ('c',))
    """
    groups: dict[object, list[str]] = {}
    for term, c in _colours(situation).items():
        groups.setdefault(c, []).append(term)
    return tuple(sorted(tuple(sorted(g)) for g in groups.values()))


@lru_cache(maxsize=8192)
def collapse(situation: Situation) -> RoleView:
    """The :class:`RoleView` of ``situation``: its classes and its quotient."""
    classes = role_classes(situation)
    rep = {t: cls[0] for cls in classes for t in cls}
    quotient = Situation(frozenset(a.substitute(rep) for a in situation.atoms))
    return RoleView(quotient, classes, tuple(sorted(rep.items())))


@lru_cache(maxsize=8192)
def abstract_roles(situation: Situation) -> Situation:
    """φ_role(s): the renaming abstraction of the quotient by role classes.

    A fixed point of :func:`~wrra.relational.abstraction.abstract`, so tables keyed
    by it read and write through :class:`~wrra.relational.policy.AbstractPolicy`
    unchanged.
    """
    return abstract(collapse(situation).situation)


@lru_cache(maxsize=65536)
def abstract_behavior_roles(behavior: Atom, situation: Situation) -> Atom:
    """The abstract behavior of ``behavior`` in ``situation`` under φ_role: each
    argument becomes the variable of its role class; an argument the situation
    does not have becomes a fresh variable."""
    view = collapse(situation)
    return abstract_behavior(view.behavior(behavior), view.situation)


@lru_cache(maxsize=65536)
def grounding_roles(abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
    """Every ground behavior ``abstract_behavior`` covers in ``situation`` under
    φ_role: its variables range over the whole role class they stand for. Sorted
    by str; a variable φ_role(s) does not have gives nothing."""
    view = collapse(situation)
    found: set[Atom] = set()
    for image in grounding(abstract_behavior, view.situation):
        options = [view.members(arg) for arg in image.args]
        for args in itertools.product(*options):
            found.add(Atom(image.predicate, args))
    return tuple(sorted(found, key=str))


def _clear_caches() -> None:
    for cached in (abstract_roles, abstract_behavior_roles, grounding_roles):
        cached.cache_clear()


# σ's canonical names depend on the predicate order; a newly declared order voids them.
on_order_change(_clear_caches)
