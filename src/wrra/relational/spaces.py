"""Gymnasium spaces of situations and behaviors.

Neither is a fixed-size array. A situation is a variable-size set of atoms, so
:class:`SituationSpace` is a :class:`gymnasium.spaces.Sequence` of atoms (and
stable-baselines3's checker treats it as the unsupported-but-valid space it is,
pointing users to :class:`~wrra.relational.wrappers.FlatFeatures`);
:class:`BehaviorSpace` subclasses :class:`gymnasium.spaces.Space` directly (as
MiniGrid's mission space does). ``contains`` is exact and ``sample`` draws from
``self.np_random``, so Gymnasium's ``check_env`` runs on them unmodified.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.vocabulary import BEHAVIOR_ARITY, PREDICATE_ARITY

__all__ = ["AtomSpace", "BehaviorSpace", "SituationSpace"]

_VARIABLES = ("X", "Y", "Z", "U", "V", "W")


def _args_ok(atom: Atom, arity: dict[str, int], abstract: bool) -> bool:
    if arity.get(atom.predicate) != atom.arity:
        return False
    return all(is_variable(a) == abstract for a in atom.args)


class AtomSpace(spaces.Space[Atom]):
    """Single atoms of the situation vocabulary (the elements of a situation)."""

    def __init__(self, abstract: bool = False, seed: int | np.random.Generator | None = None):
        self.abstract = abstract
        super().__init__(shape=None, dtype=None, seed=seed)

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def contains(self, x: Any) -> bool:
        return isinstance(x, Atom) and _args_ok(x, PREDICATE_ARITY, self.abstract)

    def __repr__(self) -> str:
        return f"AtomSpace(abstract={self.abstract})"


class SituationSpace(spaces.Sequence):
    """Situations over the navigation vocabulary: variable-size sets of atoms.

    Args:
        abstract: hold abstract situations (every argument a variable) instead of
            ground ones (every argument a constant).
        constants: constants that ``sample`` draws arguments from (ground only).
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        abstract: bool = False,
        constants: tuple[str, ...] = ("d1", "d2", "p1", "p2", "kitchen", "livingroom"),
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.abstract = abstract
        self.constants = tuple(constants)
        super().__init__(AtomSpace(abstract), seed=seed, stack=False)

    def contains(self, x: Any) -> bool:
        return isinstance(x, Situation) and all(
            _args_ok(a, PREDICATE_ARITY, self.abstract) for a in x.atoms
        )

    def sample(self, mask: Any = None, probability: Any = None) -> Situation:
        if mask is not None or probability is not None:
            raise NotImplementedError("SituationSpace.sample takes no mask or probability")
        pool = _VARIABLES if self.abstract else self.constants
        names = sorted(PREDICATE_ARITY)
        chosen = [n for n in names if self.np_random.random() < 0.3]
        atoms = [
            Atom(n, tuple(str(self.np_random.choice(pool)) for _ in range(PREDICATE_ARITY[n])))
            for n in chosen
        ]
        return Situation(frozenset(atoms))

    def __repr__(self) -> str:
        return f"SituationSpace(abstract={self.abstract})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SituationSpace) and other.abstract == self.abstract


class BehaviorSpace(spaces.Space[Atom]):
    """Behaviors: ``findDoor()``, ``goToDoor(d)``, ``goToNextPlace(p)``, ``exploration()``.

    Any well-formed behavior is in the space; whether it is applicable in the current
    situation is the env's business (``info["valid_behaviors"]``).

    Args:
        abstract: arguments are variables (abstract behaviors) instead of constants.
        max_doors: ``sample`` draws door arguments from ``d1 .. d<max_doors>``.
        max_places: ``sample`` draws place arguments from ``p1 .. p<max_places>``.
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        abstract: bool = False,
        max_doors: int = 8,
        max_places: int = 8,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.abstract = abstract
        self.max_doors = max_doors
        self.max_places = max_places
        super().__init__(shape=None, dtype=None, seed=seed)

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def contains(self, x: Any) -> bool:
        return isinstance(x, Atom) and _args_ok(x, BEHAVIOR_ARITY, self.abstract)

    def sample(self, mask: Any = None, probability: Any = None) -> Atom:
        if mask is not None or probability is not None:
            raise NotImplementedError("BehaviorSpace.sample takes no mask or probability")
        name = sorted(BEHAVIOR_ARITY)[int(self.np_random.integers(len(BEHAVIOR_ARITY)))]
        if BEHAVIOR_ARITY[name] == 0:
            return Atom(name)
        if self.abstract:
            arg = _VARIABLES[int(self.np_random.integers(len(_VARIABLES)))]
        elif name == "goToDoor":
            arg = f"d{int(self.np_random.integers(1, self.max_doors + 1))}"
        else:
            arg = f"p{int(self.np_random.integers(1, self.max_places + 1))}"
        return Atom(name, (arg,))

    def __repr__(self) -> str:
        return f"BehaviorSpace(abstract={self.abstract})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BehaviorSpace) and other.abstract == self.abstract
