"""The spaces of the navigation env: :mod:`wrra.relational.spaces` over :data:`NAVIGATION`.

>>> from wrra.relational import Atom
>>> space = BehaviorSpace(max_doors=2, seed=0)
>>> space.contains(Atom.parse("goToDoor(d1)")), space.contains(Atom.parse("fly()"))
(True, False)
>>> valid = [Atom.parse("findDoor()"), Atom.parse("goToDoor(d2)")]
>>> space.sample(mask=valid) in valid
True
"""

from __future__ import annotations

import numpy as np

from wrra.navigation.vocabulary import NAVIGATION
from wrra.relational import spaces

__all__ = ["BehaviorSpace", "SituationSpace"]

#: Constants that ground situation samples draw from, for every argument type.
SAMPLE_CONSTANTS = ("d1", "d2", "p1", "p2", "kitchen", "livingroom")


class SituationSpace(spaces.SituationSpace):
    """Situations over the navigation predicates.

    Args:
        abstract: hold abstract situations instead of ground ones.
        constants: constants that ``sample`` draws arguments from (ground only).
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        abstract: bool = False,
        constants: tuple[str, ...] = SAMPLE_CONSTANTS,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        pools = dict.fromkeys(("room", "door", "place"), tuple(constants))
        super().__init__(NAVIGATION, abstract=abstract, constants=pools, seed=seed)


class BehaviorSpace(spaces.BehaviorSpace):
    """Behaviors: ``findDoor()``, ``goToDoor(d)``, ``goToNextPlace(p)``, ``exploration()``.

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
        self.max_doors = max_doors
        self.max_places = max_places
        pools = {
            "door": tuple(f"d{i}" for i in range(1, max_doors + 1)),
            "place": tuple(f"p{i}" for i in range(1, max_places + 1)),
        }
        super().__init__(NAVIGATION, abstract=abstract, constants=pools, seed=seed)
