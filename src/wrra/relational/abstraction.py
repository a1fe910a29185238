"""Abstraction φ, grounding and matching (the paper's section 2.2).

φ replaces the constants of a ground situation by variables. The paper only asks
that situations equal up to a renaming of constants share one abstract situation;
the canonical naming that makes this a true invariant is ours:

1. every term gets a colour: the predicates and argument positions it occurs in;
2. colours are refined as in colour refinement (Weisfeiler-Leman): a term's new
   colour adds the colours of the terms it shares an atom with, until stable;
3. terms still tied are individualized one at a time, and the lexicographically
   smallest renamed situation over those choices wins. Ties between
   interchangeable terms (swapping them maps the situation onto itself) are cut
   to one branch, so the search stays small for our mostly unary predicates.

Variables are named by rank: ``X``, ``Y``, ``Z``, ``U``, ``V``, ``W``, then
``X6``, ``X7`` and so on. Arguments that are already variables are renamed like
constants, so ``abstract(abstract(s)) == abstract(s)``. When every atom has at most
one argument, terms of one colour are always interchangeable, so step 3 reduces to
naming them in the order of their names (no search).

Situations with more than :data:`MAX_TERMS` terms (:data:`MAX_LINKED_TERMS` when an
atom has several arguments) are refused with :class:`AbstractionError`, so that no
input makes φ run for minutes.

This φ keeps one variable per term, so the number of terms of a kind is part of
σ; :mod:`wrra.relational.roles` builds on it to give terms of one role one
variable (``SarsaConfig.abstraction = "roles"``, :mod:`wrra.relational.abstractions`).

>>> s = Situation.parse("on(a, b) ∧ on(b, c) ∧ clear(a) ∧ ontable(c)")
>>> print(abstract(s))
clear(X) ∧ on(X, Y) ∧ on(Y, Z) ∧ ontable(Z)
>>> grounding(Atom.parse("unstack(X, Y)"), s)
(Atom.parse('unstack(a, b)'),)
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from functools import lru_cache

from wrra.errors import WrraError
from wrra.relational.logic import Atom, Situation, is_variable, on_order_change

__all__ = [
    "MAX_LINKED_TERMS",
    "MAX_TERMS",
    "AbstractionError",
    "abstract",
    "abstract_behavior",
    "canonical_renaming",
    "grounding",
    "match",
    "variable_name",
]

_FIRST_NAMES = ("X", "Y", "Z", "U", "V", "W")

#: Leaves of the tie-breaking search before giving up; only situations with many
#: non-interchangeable but colour-equivalent terms get near it.
SEARCH_BUDGET = 20_000

#: Most distinct terms (constants or variables) of a situation that φ, grounding and
#: the policy files accept when every atom has at most one argument (φ then costs
#: O(n log n) in the terms).
MAX_TERMS = 1024

#: The same limit for situations with an atom of two or more arguments: colour
#: refinement and the tie-breaking search grow as n³ there (a cycle of 64 terms takes
#: about a second, of 128 about eight). Such situations may also hold at most
#: ``4 * MAX_LINKED_TERMS`` atoms (the matching search recurses once per atom).
MAX_LINKED_TERMS = 64


class AbstractionError(WrraError, ValueError):
    """A situation too large to name canonically (over :data:`MAX_TERMS` or
    :data:`MAX_LINKED_TERMS` terms, or more tie-breaking search than the budget)."""


def variable_name(rank: int) -> str:
    """The name of the variable of rank ``rank``: X, Y, Z, U, V, W, X6, X7, …"""
    return _FIRST_NAMES[rank] if rank < len(_FIRST_NAMES) else f"X{rank}"


# ---------------------------------------------------------------------------
# matching


def _index(situation: Situation) -> dict[tuple[str, int], list[tuple[str, ...]]]:
    index: dict[tuple[str, int], list[tuple[str, ...]]] = {}
    for atom in situation.atoms:
        index.setdefault((atom.predicate, atom.arity), []).append(atom.args)
    for rows in index.values():
        rows.sort()
    return index


def _solutions(
    pattern: list[Atom],
    index: dict[tuple[str, int], list[tuple[str, ...]]],
    binding: dict[str, str],
    injective: bool,
) -> Iterator[dict[str, str]]:
    """Every extension of ``binding`` that makes all ``pattern`` atoms true."""
    used = set(binding.values()) if injective else set()

    def extend(i: int) -> Iterator[dict[str, str]]:
        if i == len(pattern):
            yield dict(binding)
            return
        atom = pattern[i]
        for row in index.get((atom.predicate, atom.arity), ()):
            added: list[str] = []
            ok = True
            for term, value in zip(atom.args, row, strict=True):
                if not is_variable(term):
                    ok = term == value
                elif term in binding:
                    ok = binding[term] == value
                elif injective and value in used:
                    ok = False
                else:
                    binding[term] = value
                    added.append(term)
                    if injective:
                        used.add(value)
                if not ok:
                    break
            if ok:
                yield from extend(i + 1)
            for term in added:
                if injective:
                    used.discard(binding[term])
                del binding[term]

    yield from extend(0)


def _order(pattern: Iterable[Atom], situation: Situation, bound: Iterable[str] = ()) -> list[Atom]:
    """The pattern's atoms in search order: atoms with few candidate rows first, but
    always one that shares a variable with those placed before (or with ``bound``)
    when there is one, so that a chain of binary atoms is followed along the chain
    instead of guessed at both ends."""
    counts: dict[tuple[str, int], int] = {}
    for atom in situation.atoms:
        key = (atom.predicate, atom.arity)
        counts[key] = counts.get(key, 0) + 1
    left = sorted(pattern, key=lambda a: (counts.get((a.predicate, a.arity), 0), a.sort_key()))
    if all(a.arity <= 1 for a in left):
        return left
    known = set(bound)
    ordered: list[Atom] = []
    while left:
        pick = next((a for a in left if any(t in known for t in a.args)), left[0])
        left.remove(pick)
        ordered.append(pick)
        known.update(t for t in pick.args if is_variable(t))
    return ordered


def match(pattern: Situation | Iterable[Atom], situation: Situation) -> list[dict[str, str]]:
    """All substitutions of the pattern's variables making every pattern atom true.

    The pattern is a conjunction with variables (upper case) and possibly constants;
    it is partial: ``situation`` may hold other atoms too. Two variables may be bound
    to the same constant. The substitutions are sorted.

    >>> match(Situation.parse("clear(Y)"), Situation.parse("clear(b) ∧ clear(a)"))
    [{'Y': 'a'}, {'Y': 'b'}]
    """
    atoms = pattern.atoms if isinstance(pattern, Situation) else frozenset(pattern)
    found = _solutions(_order(atoms, situation), _index(situation), {}, injective=False)
    return sorted(found, key=lambda b: sorted(b.items()))


# ---------------------------------------------------------------------------
# canonical naming


class _Canon:
    """Colour refinement plus tie-breaking search over one situation."""

    def __init__(self, situation: Situation) -> None:
        self.situation = situation
        self.atoms = situation.sorted_atoms()
        self.terms = sorted({t for a in self.atoms for t in a.args})
        self.multi_arg = any(a.arity > 1 for a in self.atoms)
        limit = MAX_LINKED_TERMS if self.multi_arg else MAX_TERMS
        if self.multi_arg and len(self.atoms) > 4 * MAX_LINKED_TERMS:
            raise AbstractionError(
                f"a situation with atoms of several arguments has {len(self.atoms)} atoms, "
                f"over the limit of {4 * MAX_LINKED_TERMS}"
            )
        if len(self.terms) > limit:
            kind = "with atoms of several arguments " if self.multi_arg else ""
            raise AbstractionError(
                f"a situation {kind}has {len(self.terms)} terms, over the limit of {limit} "
                f"(it begins {' ∧ '.join(str(a) for a in self.atoms[:3])} ∧ …)"
            )
        self.occurrences: dict[str, list[tuple[int, int]]] = {t: [] for t in self.terms}
        for i, atom in enumerate(self.atoms):
            for pos, term in enumerate(atom.args):
                self.occurrences[term].append((i, pos))
        self.heads = [(a.sort_key()[0], a.predicate, a.arity) for a in self.atoms]
        self.leaves = 0

    @staticmethod
    def _rerank(keys: dict[str, object]) -> dict[str, int]:
        distinct = sorted(set(keys.values()))  # type: ignore[type-var]
        rank = {k: r for r, k in enumerate(distinct)}
        return {t: rank[k] for t, k in keys.items()}

    def initial(self) -> dict[str, int]:
        keys = {
            t: tuple(sorted((*self.heads[i], pos) for i, pos in occ))
            for t, occ in self.occurrences.items()
        }
        return self._rerank(keys)

    def refine(self, ranks: dict[str, int]) -> dict[str, int]:
        if not self.multi_arg:
            return ranks  # unary atoms carry no neighbourhood to refine with
        cells = len(set(ranks.values()))
        while True:
            keys = {
                t: (
                    ranks[t],
                    tuple(
                        sorted(
                            (*self.heads[i], pos, tuple(ranks[x] for x in self.atoms[i].args))
                            for i, pos in occ
                        )
                    ),
                )
                for t, occ in self.occurrences.items()
            }
            ranks = self._rerank(keys)
            new_cells = len(set(ranks.values()))
            if new_cells == cells:
                return ranks
            cells = new_cells

    def swap_is_automorphism(self, a: str, b: str) -> bool:
        swap = {a: b, b: a}
        atoms = self.situation.atoms
        return all(atom.substitute(swap) in atoms for atom in self.atoms)

    def leaf(self, ranks: dict[str, int]) -> tuple[tuple[object, ...], dict[str, int]]:
        labelled = tuple(
            sorted(
                (h[0], h[1], tuple(ranks[x] for x in a.args))
                for h, a in zip(self.heads, self.atoms, strict=True)
            )
        )
        return labelled, ranks

    def search(self, ranks: dict[str, int]) -> tuple[tuple[object, ...], dict[str, int]]:
        ranks = self.refine(ranks)
        cells: dict[int, list[str]] = {}
        for t in self.terms:
            cells.setdefault(ranks[t], []).append(t)
        tied = [cells[r] for r in sorted(cells) if len(cells[r]) > 1]
        if not tied:
            self.leaves += 1
            if self.leaves > SEARCH_BUDGET:
                raise AbstractionError(
                    f"canonical naming of {self.situation} needs more than "
                    f"{SEARCH_BUDGET} tie-breaking branches"
                )
            return self.leaf(ranks)
        cell = tied[0]
        best: tuple[tuple[object, ...], dict[str, int]] | None = None
        explored: list[str] = []
        for member in cell:
            # A member interchangeable with an explored one yields the same leaves.
            if any(self.swap_is_automorphism(e, member) for e in explored):
                continue
            explored.append(member)
            keys = {t: (r, 0 if t == member else 1) for t, r in ranks.items()}
            result = self.search(self._rerank(keys))  # type: ignore[arg-type]
            if best is None or result[0] < best[0]:
                best = result
        assert best is not None
        return best


@lru_cache(maxsize=8192)
def _renaming(situation: Situation) -> tuple[tuple[str, str], ...]:
    canon = _Canon(situation)
    if not canon.terms:
        return ()
    if canon.multi_arg:
        _, ranks = canon.search(canon.initial())
    else:
        # Unary atoms: terms of one colour are interchangeable, and the search would
        # individualize them in name order; do that directly.
        initial = canon.initial()
        ranks = canon._rerank({t: (initial[t], t) for t in canon.terms})
    return tuple((t, variable_name(r)) for t, r in sorted(ranks.items()))


def canonical_renaming(situation: Situation) -> dict[str, str]:
    """The map from each term of ``situation`` to its canonical variable, so that
    ``abstract(situation) == Situation(a.substitute(mapping) for a in situation)``."""
    return dict(_renaming(situation))


@lru_cache(maxsize=8192)
def abstract(situation: Situation) -> Situation:
    """φ(s): the abstract situation with canonically named variables.

    Situations equal up to a renaming of their terms give equal results, and
    ``len(abstract(s)) == len(s)``.
    """
    mapping = dict(_renaming(situation))
    return Situation(frozenset(a.substitute(mapping) for a in situation.atoms))


# ---------------------------------------------------------------------------
# behaviors


def _variable_rank(name: str) -> int:
    if name in _FIRST_NAMES:
        return _FIRST_NAMES.index(name)
    return int(name[1:])


def _isomorphism_exists(
    sigma_atoms: list[Atom], situation: Situation, index: dict, binding: dict[str, str]
) -> bool:
    pattern = _order(sigma_atoms, situation, binding)
    return next(_solutions(pattern, index, dict(binding), injective=True), None) is not None


@lru_cache(maxsize=65536)
def abstract_behavior(behavior: Atom, situation: Situation) -> Atom:
    """The canonical abstract behavior of ``behavior`` in ``situation``.

    Among all substitutions θ that map φ(s) onto s, the one giving the smallest
    abstract behavior (variables compared by rank) is used, so interchangeable
    constants give the same abstract behavior. An argument that does not occur in
    ``situation`` becomes a fresh variable ranked after those of φ(s).

    >>> s = Situation.parse("holding(a) ∧ clear(b) ∧ clear(c)")
    >>> [str(abstract_behavior(Atom.parse(b), s)) for b in ("stack(a, b)", "stack(a, c)")]
    ['stack(Z, X)', 'stack(Z, X)']
    """
    sigma = abstract(situation)
    sigma_terms = sorted({t for a in sigma.atoms for t in a.args}, key=_variable_rank)
    terms = {t for a in situation.atoms for t in a.args}
    if all(a.arity <= 1 for a in situation.atoms):
        return _unary_abstract_behavior(behavior, situation, sigma, sigma_terms)
    pattern = _order(sigma.atoms, situation)
    index = _index(situation)
    binding: dict[str, str] = {}  # variable of φ(s) -> term of s
    chosen: dict[str, str] = {}  # term of the behavior -> variable
    fresh = len(sigma_terms)
    for arg in behavior.args:
        if arg in chosen:
            continue
        if arg not in terms:
            chosen[arg] = variable_name(fresh)
            fresh += 1
            continue
        for var in sigma_terms:
            if var in binding:
                continue
            trial = {**binding, var: arg}
            if _isomorphism_exists(pattern, situation, index, trial):
                binding = trial
                chosen[arg] = var
                break
        else:  # pragma: no cover - some θ always maps φ(s) onto s
            raise AssertionError(f"no variable of {sigma} stands for {arg} in {situation}")
    return behavior.substitute(chosen)


@lru_cache(maxsize=65536)
def _grounding(abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
    sigma = abstract(situation)
    sigma_terms = {t for a in sigma.atoms for t in a.args}
    variables = list(dict.fromkeys(a for a in abstract_behavior.args if is_variable(a)))
    if any(v not in sigma_terms for v in variables):
        return ()
    if all(a.arity <= 1 for a in situation.atoms):
        return _unary_grounding(abstract_behavior, situation, sigma, variables)
    pattern = _order(sigma.atoms, situation)
    index = _index(situation)
    constants = sorted({t for a in situation.atoms for t in a.args})
    found: set[Atom] = set()

    def assign(i: int, binding: dict[str, str]) -> None:
        if i == len(variables):
            found.add(abstract_behavior.substitute(binding))
            return
        for value in constants:
            if value in binding.values():
                continue
            trial = {**binding, variables[i]: value}
            if _isomorphism_exists(pattern, situation, index, trial):
                assign(i + 1, trial)

    assign(0, {})
    return tuple(sorted(found, key=str))


def _unary_abstract_behavior(
    behavior: Atom, situation: Situation, sigma: Situation, sigma_terms: list[str]
) -> Atom:
    # Unary: a variable of φ(s) can stand for a term exactly when both occur in the
    # same predicates, so each argument takes the first free variable of its colour.
    have = _colours(situation)
    want = _colours(sigma)
    chosen: dict[str, str] = {}
    taken: set[str] = set()
    fresh = len(sigma_terms)
    for arg in behavior.args:
        if arg in chosen:
            continue
        if arg not in have:
            chosen[arg] = variable_name(fresh)
            fresh += 1
            continue
        var = next(v for v in sigma_terms if v not in taken and want[v] == have[arg])
        chosen[arg] = var
        taken.add(var)
    return behavior.substitute(chosen)


def _colours(situation: Situation) -> dict[str, frozenset[str]]:
    """Each term of a unary situation with the predicates it occurs in."""
    found: dict[str, set[str]] = {}
    for atom in situation.atoms:
        for term in atom.args:
            found.setdefault(term, set()).add(atom.predicate)
    return {t: frozenset(p) for t, p in found.items()}


def _unary_grounding(
    alpha: Atom, situation: Situation, sigma: Situation, variables: list[str]
) -> tuple[Atom, ...]:
    # In a unary situation the maps of φ(s) onto s are exactly the bijections that keep
    # each term's set of predicates, so a variable grounds to any term of its colour.
    want = _colours(sigma)
    by_colour: dict[frozenset[str], list[str]] = {}
    for term, colour in sorted(_colours(situation).items()):
        by_colour.setdefault(colour, []).append(term)
    found: set[Atom] = set()

    def assign(i: int, binding: dict[str, str]) -> None:
        if i == len(variables):
            found.add(alpha.substitute(binding))
            return
        for value in by_colour.get(want[variables[i]], ()):
            if value not in binding.values():
                assign(i + 1, {**binding, variables[i]: value})

    assign(0, {})
    return tuple(sorted(found, key=str))


def grounding(abstract_behavior: Atom, situation: Situation) -> tuple[Atom, ...]:
    """All ground behaviors that ``abstract_behavior`` covers in ``situation``.

    The variables of ``abstract_behavior`` are those of φ(s); each substitution θ
    that maps φ(s) onto s gives the ground behavior αθ. Sorted by ``str``; a
    variable that φ(s) does not have gives nothing. Constants stay as they are.
    """
    return _grounding(abstract_behavior, situation)


def _clear_caches() -> None:
    for cached in (_renaming, abstract, abstract_behavior, _grounding):
        cached.cache_clear()


# φ's canonical names depend on the predicate order; a newly declared order voids them.
on_order_change(_clear_caches)
