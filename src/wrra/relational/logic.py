"""Atoms and situations: the ground and abstract relational values.

An :class:`Atom` is a predicate applied to arguments, written as in the paper:
``on(a, b)``, ``handEmpty()``. Arguments starting with an upper-case letter are
variables (``X``, ``Y``), anything else is a constant (``a``, ``table1``).
A :class:`Situation` is an immutable conjunction of atoms that lists only its true
atoms; it prints with `` ∧ `` in a canonical sorted order.

Nothing here knows a domain: the predicates of a task (e.g. :mod:`wrra.navigation`'s)
are data, and a vocabulary only declares the order they print in.

>>> s = Situation.parse("ontable(b) ∧ holding(a)")
>>> str(s)
'holding(a) ∧ ontable(b)'
>>> Atom.parse("stack(a, b)").args
('a', 'b')
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

__all__ = [
    "Atom",
    "Situation",
    "declare_order",
    "declared_order",
    "is_variable",
    "on_order_change",
]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SEPARATORS = ("∧", "&", ",")

# The canonical order of predicates. The core knows no domain: a vocabulary declares its
# predicates (wrra.navigation does at import), so that situations print in the order its
# readers expect; undeclared predicates sort after the declared ones, alphabetically.
_RANK: dict[str, int] = {}
_ON_ORDER_CHANGE: list[Callable[[], None]] = []


def declare_order(predicates: Iterable[str]) -> None:
    """Place ``predicates`` in the canonical atom order, after those declared before.

    The order is append-only: a predicate declared again keeps its first place, so the
    canonical form of a situation over declared predicates never changes. Caches that
    depend on the order (φ's) are cleared when a new predicate is placed. Declare a
    vocabulary once, when its module is imported, before any situation is abstracted.

    Raises:
        ValueError: a name that is not a predicate name.
    """
    added = False
    for name in predicates:
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            raise ValueError(f"predicate {name!r} is not a name")
        if name not in _RANK:
            _RANK[name] = len(_RANK)
            added = True
    if added:
        for clear in _ON_ORDER_CHANGE:
            clear()


def declared_order() -> tuple[str, ...]:
    """The declared predicates, in canonical order."""
    return tuple(sorted(_RANK, key=_RANK.__getitem__))


def on_order_change(callback: Callable[[], None]) -> None:
    """Call ``callback`` whenever :func:`declare_order` places a new predicate."""
    _ON_ORDER_CHANGE.append(callback)


def is_variable(term: str) -> bool:
    """True for a variable (starts upper case), False for a constant."""
    return term[:1].isupper()


def _error(text: str, pos: int, what: str) -> ValueError:
    caret = " " * pos + "^"
    return ValueError(f"{what} at character {pos}:\n  {text}\n  {caret}")


@dataclass(frozen=True, slots=True)
class Atom:
    """A predicate with a tuple of arguments (constants or variables)."""

    predicate: str
    args: tuple[str, ...] = ()
    # Atoms key every Q table and situation set: hash once, not on every lookup.
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.args, tuple):
            object.__setattr__(self, "args", tuple(self.args))
        if not isinstance(self.predicate, str) or not _NAME.fullmatch(self.predicate):
            raise ValueError(f"atom predicate {self.predicate!r} is not a name")
        for i, arg in enumerate(self.args):
            if not isinstance(arg, str) or not _NAME.fullmatch(arg):
                raise ValueError(f"argument {i} of {self.predicate} is not a name: {arg!r}")
        object.__setattr__(self, "_hash", hash((self.predicate, self.args)))

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self):
        # String hashes differ between processes, so rebuild rather than restore _hash.
        return (Atom, (self.predicate, self.args))

    def sort_key(self) -> tuple[int, str, tuple[str, ...]]:
        """Canonical order: declared predicates first (:func:`declare_order`), then
        by name and arguments."""
        return (_RANK.get(self.predicate, len(_RANK)), self.predicate, self.args)

    def __lt__(self, other: Atom) -> bool:
        return self.sort_key() < other.sort_key()

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def is_ground(self) -> bool:
        """True when no argument is a variable."""
        return not any(is_variable(a) for a in self.args)

    def substitute(self, mapping: dict[str, str]) -> Atom:
        """The atom with each argument found in ``mapping`` replaced."""
        return Atom(self.predicate, tuple(mapping.get(a, a) for a in self.args))

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(self.args)})"

    def __repr__(self) -> str:
        return f"Atom.parse({str(self)!r})"

    @classmethod
    def parse(cls, text: str) -> Atom:
        """Read one atom, e.g. ``stack(a, b)``; ``handEmpty`` without parentheses is
        accepted for arity-0 atoms. Malformed text raises ``ValueError``."""
        atom, end = _parse_atom(text, _skip(text, 0))
        end = _skip(text, end)
        if end != len(text):
            raise _error(text, end, "unexpected text after the atom")
        return atom


def _skip(text: str, pos: int) -> int:
    while pos < len(text) and text[pos].isspace():
        pos += 1
    return pos


def _parse_atom(text: str, pos: int) -> tuple[Atom, int]:
    m = _NAME.match(text, pos)
    if not m:
        raise _error(text, pos, "expected a predicate name")
    predicate = m.group()
    pos = _skip(text, m.end())
    if pos >= len(text) or text[pos] != "(":
        return Atom(predicate), pos
    pos = _skip(text, pos + 1)
    args: list[str] = []
    if pos < len(text) and text[pos] == ")":
        return Atom(predicate), pos + 1
    while True:
        m = _NAME.match(text, pos)
        if not m:
            raise _error(text, pos, f"expected an argument of {predicate}")
        args.append(m.group())
        pos = _skip(text, m.end())
        if pos < len(text) and text[pos] == ",":
            pos = _skip(text, pos + 1)
            continue
        if pos < len(text) and text[pos] == ")":
            return Atom(predicate, tuple(args)), pos + 1
        raise _error(text, pos, f"expected ',' or ')' in the arguments of {predicate}")


@dataclass(frozen=True, slots=True)
class Situation:
    """An immutable conjunction of true atoms; equal situations hash equal.

    ``atoms`` is a frozenset, so order never matters; iteration and ``str`` use the
    canonical sorted order.
    """

    atoms: frozenset[Atom] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        if not isinstance(self.atoms, frozenset):
            object.__setattr__(self, "atoms", frozenset(self.atoms))
        for atom in self.atoms:
            if not isinstance(atom, Atom):
                raise TypeError(f"a situation holds atoms, not {type(atom).__name__}")

    @classmethod
    def of(cls, *atoms: Atom | str) -> Situation:
        """Build from atoms or their text: ``Situation.of("handEmpty()", "clear(a)")``."""
        return cls(frozenset(a if isinstance(a, Atom) else Atom.parse(a) for a in atoms))

    @classmethod
    def parse(cls, text: str) -> Situation:
        """Read a conjunction joined by ``∧``, ``&`` or ``,``; empty text is the empty
        situation. Malformed text raises ``ValueError`` pointing at the character."""
        atoms: list[Atom] = []
        pos = _skip(text, 0)
        if pos == len(text):
            return cls()
        while True:
            atom, pos = _parse_atom(text, pos)
            atoms.append(atom)
            pos = _skip(text, pos)
            if pos == len(text):
                return cls(frozenset(atoms))
            if text[pos] not in _SEPARATORS:
                raise _error(text, pos, "expected '∧', '&' or ',' between atoms")
            pos = _skip(text, pos + 1)
            if pos == len(text):
                raise _error(text, pos, "expected an atom after the separator")

    def sorted_atoms(self) -> tuple[Atom, ...]:
        """The atoms in canonical order (declared predicates first, then by name and
        arguments)."""
        return tuple(sorted(self.atoms, key=Atom.sort_key))

    def __iter__(self) -> Iterator[Atom]:
        return iter(self.sorted_atoms())

    def __len__(self) -> int:
        return len(self.atoms)

    def __contains__(self, atom: object) -> bool:
        if isinstance(atom, str):
            atom = Atom.parse(atom)
        return atom in self.atoms

    def __str__(self) -> str:
        return " ∧ ".join(str(a) for a in self.sorted_atoms())

    def __repr__(self) -> str:
        return f"Situation.parse({str(self)!r})"

    @property
    def is_ground(self) -> bool:
        return all(a.is_ground for a in self.atoms)

    @property
    def constants(self) -> tuple[str, ...]:
        """The constants that appear in the atoms, sorted."""
        return tuple(sorted({x for a in self.atoms for x in a.args if not is_variable(x)}))

    def with_predicate(self, predicate: str) -> tuple[Atom, ...]:
        """The atoms of one predicate, in canonical order."""
        return tuple(sorted((a for a in self.atoms if a.predicate == predicate), key=Atom.sort_key))

    def holds(self, predicate: str, *args: str) -> bool:
        """True when ``predicate(args)`` is one of the atoms."""
        return Atom(predicate, args) in self.atoms

    def union(self, atoms: Iterable[Atom]) -> Situation:
        return Situation(self.atoms | frozenset(atoms))
