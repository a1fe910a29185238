"""Vocabularies: the predicates and behaviors of a task, as data.

The relational core works on any predicates. A task names its own in a
:class:`Vocabulary` (one :class:`Symbol` per predicate or behavior, with the types of
its arguments and what it means); policies, spaces and wrappers that need to know
which names exist take the vocabulary as an argument.

>>> blocks = Vocabulary(
...     predicates=(Symbol("on", ("block", "block")), Symbol("clear", ("block",))),
...     behaviors=(Symbol("unstack", ("block", "block")),),
... )
>>> blocks.check_behavior(Atom.parse("unstack(a, b)"))
Atom.parse('unstack(a, b)')
>>> blocks.check_behavior(Atom.parse("fly()"))
Traceback (most recent call last):
...
ValueError: unknown behavior 'fly' (known: unstack/2)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from wrra.markdown import markdown_table
from wrra.relational.logic import Atom, Situation

__all__ = ["Symbol", "Vocabulary"]


@dataclass(frozen=True, slots=True)
class Symbol:
    """A predicate or behavior name with the types of its arguments.

    Attributes:
        name: the name, e.g. ``"on"``.
        arg_types: one type name per argument (e.g. ``("block", "block")``); spaces
            draw sample arguments per type.
        meaning: when the atom is true (a predicate) or what it does (a behavior).
    """

    name: str
    arg_types: tuple[str, ...] = ()
    meaning: str = ""

    def __post_init__(self) -> None:
        Atom(self.name)  # the same name rules as atoms
        if not isinstance(self.arg_types, tuple):
            object.__setattr__(self, "arg_types", tuple(self.arg_types))

    @property
    def arity(self) -> int:
        return len(self.arg_types)

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.arg_types)})"


def _by_name(symbols: Iterable[Symbol], kind: str) -> dict[str, Symbol]:
    out: dict[str, Symbol] = {}
    for symbol in symbols:
        if not isinstance(symbol, Symbol):
            raise TypeError(f"a vocabulary lists Symbols, not {type(symbol).__name__}")
        if symbol.name in out:
            raise ValueError(f"{kind} {symbol.name!r} is listed twice")
        out[symbol.name] = symbol
    return out


@dataclass(frozen=True)
class Vocabulary:
    """The predicates and behaviors of a task, each listed once, in display order.

    Args:
        predicates: the situation predicates.
        behaviors: the behaviors (ground actions; abstract ones have variables).

    Raises:
        ValueError: a name listed twice.
    """

    predicates: tuple[Symbol, ...]
    behaviors: tuple[Symbol, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "predicates", tuple(self.predicates))
        object.__setattr__(self, "behaviors", tuple(self.behaviors))
        _by_name(self.predicates, "predicate")
        _by_name(self.behaviors, "behavior")

    @property
    def predicate_arity(self) -> dict[str, int]:
        """``{name: arity}`` of the predicates, in display order."""
        return {p.name: p.arity for p in self.predicates}

    @property
    def behavior_arity(self) -> dict[str, int]:
        """``{name: arity}`` of the behaviors, in display order."""
        return {b.name: b.arity for b in self.behaviors}

    @property
    def predicate_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.predicates)

    @property
    def behavior_names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.behaviors)

    def predicate(self, name: str) -> Symbol:
        """The predicate called ``name``.

        Raises:
            KeyError: no such predicate.
        """
        return _by_name(self.predicates, "predicate")[name]

    def behavior(self, name: str) -> Symbol:
        """The behavior called ``name``.

        Raises:
            KeyError: no such behavior.
        """
        return _by_name(self.behaviors, "behavior")[name]

    @staticmethod
    def _check(atom: Atom, arity: Mapping[str, int], kind: str) -> Atom:
        expected = arity.get(atom.predicate)
        if expected is None:
            known = ", ".join(f"{n}/{k}" for n, k in arity.items())
            raise ValueError(f"unknown {kind} {atom.predicate!r} (known: {known})")
        if atom.arity != expected:
            raise ValueError(
                f"{kind} {atom.predicate} takes {expected} argument(s), got {atom.arity}: {atom}"
            )
        return atom

    def check_behavior(self, behavior: Atom) -> Atom:
        """Return ``behavior`` if it names a known behavior with the right arity.

        Raises:
            ValueError: unknown behavior or wrong number of arguments.
        """
        return self._check(behavior, self.behavior_arity, "behavior")

    def check_atom(self, atom: Atom) -> Atom:
        """Return ``atom`` if it names a known predicate with the right arity.

        Raises:
            ValueError: unknown predicate or wrong number of arguments.
        """
        return self._check(atom, self.predicate_arity, "predicate")

    def check_situation(self, situation: Situation) -> Situation:
        """Return ``situation`` if every atom names a known predicate.

        Raises:
            ValueError: the first unknown atom, in canonical order.
        """
        arity = self.predicate_arity
        for atom in situation:
            self._check(atom, arity, "predicate")
        return situation

    def parse_behavior(self, action: Atom | str) -> Atom:
        """An ``Atom`` or its text (``"unstack(a, b)"``) as a checked behavior atom.

        Raises:
            ValueError: malformed text, unknown behavior or wrong arity.
            TypeError: neither an ``Atom`` nor a string.
        """
        if isinstance(action, str):
            action = Atom.parse(action)
        elif not isinstance(action, Atom):
            raise TypeError(f"a behavior is an Atom or its text, not {type(action).__name__}")
        return self.check_behavior(action)

    def markdown(self) -> str:
        """The vocabulary as a markdown table (atom, kind, meaning)."""
        rows = [[f"``{p}``", "predicate", p.meaning] for p in self.predicates]
        rows += [[f"``{b}``", "behavior", b.meaning] for b in self.behaviors]
        return markdown_table(["atom", "kind", "meaning"], rows)
