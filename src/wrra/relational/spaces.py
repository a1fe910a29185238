"""Gymnasium spaces of situations and behaviors over a :class:`Vocabulary`.

Neither is a fixed-size array. A situation is a variable-size set of atoms, so
:class:`SituationSpace` is a :class:`gymnasium.spaces.Sequence` of atoms (and
stable-baselines3's checker treats it as the unsupported-but-valid space it is);
:class:`BehaviorSpace` subclasses :class:`gymnasium.spaces.Space` directly (as
MiniGrid's mission space does). ``contains`` is exact and ``sample`` draws from
``self.np_random``, so Gymnasium's ``check_env`` runs on them unmodified.

Random behaviors are mostly inapplicable in a given situation, so
``BehaviorSpace.sample(mask=info["valid_behaviors"])`` draws among the valid ones
only, as ``Discrete.sample(mask=...)`` does for an action mask:

>>> from wrra.relational.vocabulary import Symbol, Vocabulary
>>> on, unstack = Symbol("on", ("block", "block")), Symbol("unstack", ("block", "block"))
>>> blocks = Vocabulary(predicates=(on,), behaviors=(unstack,))
>>> space = BehaviorSpace(blocks, constants={"block": ("a", "b")}, seed=0)
>>> str(space.sample(mask=[Atom.parse("unstack(a, b)")]))
'unstack(a, b)'
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.vocabulary import Symbol, Vocabulary

__all__ = ["AtomSpace", "BehaviorSpace", "SituationSpace"]

#: Variables that abstract samples draw their arguments from.
VARIABLES = ("X", "Y", "Z", "U", "V", "W")


def _fits(atom: Atom, arity: Mapping[str, int], abstract: bool) -> bool:
    if arity.get(atom.predicate) != atom.arity:
        return False
    return all(is_variable(a) == abstract for a in atom.args)


def _pools(
    symbols: tuple[Symbol, ...], constants: Mapping[str, tuple[str, ...]] | None
) -> dict[str, tuple[str, ...]]:
    """Sample arguments per argument type; a type without constants gets ``<type>1..3``."""
    given = {k: tuple(v) for k, v in (constants or {}).items()}
    types = sorted({t for s in symbols for t in s.arg_types})
    return {t: given.get(t) or tuple(f"{t}{i}" for i in range(1, 4)) for t in types}


class AtomSpace(spaces.Space[Atom]):
    """Single atoms over some symbols (e.g. the elements of a situation).

    Args:
        symbols: the predicates (or behaviors) the atoms may name.
        abstract: every argument a variable, instead of every argument a constant.
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        symbols: tuple[Symbol, ...],
        abstract: bool = False,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.symbols = tuple(symbols)
        self.abstract = abstract
        self._arity = {s.name: s.arity for s in self.symbols}
        super().__init__(shape=None, dtype=None, seed=seed)

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def contains(self, x: Any) -> bool:
        return isinstance(x, Atom) and _fits(x, self._arity, self.abstract)

    def __repr__(self) -> str:
        return f"AtomSpace({len(self.symbols)} symbols, abstract={self.abstract})"


class SituationSpace(spaces.Sequence):
    """Situations over a vocabulary's predicates: variable-size sets of atoms.

    Args:
        vocabulary: the predicates the atoms may name.
        abstract: hold abstract situations (every argument a variable) instead of
            ground ones (every argument a constant).
        constants: per argument type, the constants ``sample`` draws from (ground only).
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        vocabulary: Vocabulary,
        abstract: bool = False,
        constants: Mapping[str, tuple[str, ...]] | None = None,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.vocabulary = vocabulary
        self.abstract = abstract
        self.constants = _pools(vocabulary.predicates, constants)
        self._arity = vocabulary.predicate_arity
        super().__init__(AtomSpace(vocabulary.predicates, abstract), seed=seed, stack=False)

    def contains(self, x: Any) -> bool:
        return isinstance(x, Situation) and all(
            _fits(a, self._arity, self.abstract) for a in x.atoms
        )

    def sample(self, mask: Any = None, probability: Any = None) -> Situation:
        """A random situation: each predicate present with probability 0.3."""
        if mask is not None or probability is not None:
            raise NotImplementedError("SituationSpace.sample takes no mask or probability")
        symbols = sorted(self.vocabulary.predicates, key=lambda s: s.name)
        chosen = [s for s in symbols if self.np_random.random() < 0.3]
        atoms = [
            Atom(
                s.name,
                tuple(
                    str(self.np_random.choice(VARIABLES if self.abstract else self.constants[t]))
                    for t in s.arg_types
                ),
            )
            for s in chosen
        ]
        return Situation(frozenset(atoms))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(abstract={self.abstract})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, SituationSpace)
            and other.vocabulary == self.vocabulary
            and other.abstract == self.abstract
        )


class BehaviorSpace(spaces.Space[Atom]):
    """Behaviors of a vocabulary.

    Any well-formed behavior is in the space; whether it is applicable in the current
    situation is the env's business (``info["valid_behaviors"]``), and
    ``sample(mask=info["valid_behaviors"])`` draws among those only.

    Args:
        vocabulary: the behaviors.
        abstract: arguments are variables (abstract behaviors) instead of constants.
        constants: per argument type, the constants ``sample`` draws from.
        seed: seed of the space's own generator.
    """

    def __init__(
        self,
        vocabulary: Vocabulary,
        abstract: bool = False,
        constants: Mapping[str, tuple[str, ...]] | None = None,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.vocabulary = vocabulary
        self.abstract = abstract
        self.constants = _pools(vocabulary.behaviors, constants)
        self._arity = vocabulary.behavior_arity
        super().__init__(shape=None, dtype=None, seed=seed)

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def contains(self, x: Any) -> bool:
        return isinstance(x, Atom) and _fits(x, self._arity, self.abstract)

    def sample(self, mask: Collection[Atom] | None = None, probability: Any = None) -> Atom:
        """A random behavior; with ``mask`` (e.g. ``info["valid_behaviors"]``), a
        uniform draw among the masked behaviors, sorted by ``str`` first so the draw
        depends only on the seed.

        Raises:
            ValueError: a mask that is empty or holds a behavior not in the space.
            NotImplementedError: a ``probability`` argument.
        """
        if probability is not None:
            raise NotImplementedError("BehaviorSpace.sample takes no probability")
        if mask is not None:
            return self._sample_masked(mask)
        symbols = sorted(self.vocabulary.behaviors, key=lambda s: s.name)
        symbol = symbols[int(self.np_random.integers(len(symbols)))]
        args = []
        for t in symbol.arg_types:
            pool = VARIABLES if self.abstract else self.constants[t]
            args.append(pool[int(self.np_random.integers(len(pool)))])
        return Atom(symbol.name, tuple(args))

    def _sample_masked(self, mask: Collection[Atom]) -> Atom:
        if isinstance(mask, str | Atom) or not isinstance(mask, Collection):
            raise ValueError(
                "BehaviorSpace.sample: mask must be a collection of behaviors, e.g. "
                f'info["valid_behaviors"]; got {mask!r}'
            )
        allowed = sorted(set(mask), key=str)
        if not allowed:
            raise ValueError("BehaviorSpace.sample: the mask allows no behavior")
        for behavior in allowed:
            if not self.contains(behavior):
                raise ValueError(
                    f"BehaviorSpace.sample: {behavior!r} in the mask is not in the space"
                )
        return allowed[int(self.np_random.integers(len(allowed)))]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(abstract={self.abstract})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, BehaviorSpace)
            and other.vocabulary == self.vocabulary
            and other.abstract == self.abstract
        )
