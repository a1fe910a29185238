"""Policies over relational situations: abstract tables, ordered rules, random.

Every policy here answers ``probabilities(situation, valid_behaviors)`` with a
distribution over the valid GROUND behaviors and ``sample(...)`` draws from it, so
they are interchangeable as agents. Abstract policies (:class:`AbstractPolicy`,
:class:`RulePolicy`) also answer ``abstract_probabilities``, which the two-level
learner uses as a starting abstract policy.

Files (``AbstractPolicy.save`` / ``load``, ``save_q_abstract`` /
``load_q_abstract``) are versioned JSON, written atomically::

    {"format": "wrra.abstract_policy", "version": 1,
     "policy": {"holding(X) ∧ clear(Y)": {"stack(X, Y)": 0.9, "putDown(X)": 0.1}},
     "metadata": {...}}

Keys are read back canonically (any variable names; ``&`` or ``,`` work too). A file
is refused with :class:`~wrra.errors.PolicyFormatError` naming the row when:

- a row names a predicate or behavior the given vocabulary does not know;
- a behavior has a variable its situation does not have, other than the situation's
  next variable (which :func:`~wrra.relational.abstraction.abstract_behavior` gives
  an argument outside the situation, e.g. ``pickUp(X)`` in ``handEmpty()``);
- a situation is over :data:`~wrra.relational.abstraction.MAX_TERMS` terms;
- the file has no row.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from wrra.errors import PolicyFormatError
from wrra.relational._jsonio import check_number, read_versioned, write_json_atomic
from wrra.relational.abstraction import (
    AbstractionError,
    abstract,
    abstract_behavior,
    match,
    variable_name,
)
from wrra.relational.abstractions import RENAMING, Abstraction, get_abstraction
from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.vocabulary import Vocabulary

__all__ = [
    "POLICY_FORMAT",
    "POLICY_VERSION",
    "Q_ABSTRACT_FORMAT",
    "Q_ABSTRACT_VERSION",
    "RUN_ID",
    "AbstractPolicy",
    "AbstractPolicyLike",
    "Policy",
    "RandomPolicy",
    "Rule",
    "RulePolicy",
    "load_q_abstract",
    "read_q_abstract",
    "save_q_abstract",
]

POLICY_FORMAT = "wrra.abstract_policy"
POLICY_VERSION = 1
Q_ABSTRACT_FORMAT = "wrra.q_abstract"
Q_ABSTRACT_VERSION = 1
#: Metadata key of the id that a learner's ``save`` gives both of its files.
RUN_ID = "run_id"
_SUM_TOLERANCE = 1e-6

Table = dict[Situation, dict[Atom, float]]


@runtime_checkable
class Policy(Protocol):
    """Anything that acts in a ground situation from its valid behaviors."""

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]: ...

    def sample(
        self, situation: Situation, valid_behaviors: Sequence[Atom], rng: np.random.Generator
    ) -> Atom: ...


@runtime_checkable
class AbstractPolicyLike(Protocol):
    """A policy with an opinion on abstract behaviors (a starting π_ab)."""

    def abstract_probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float] | None: ...


def _valid_abstract(
    situation: Situation, valid_behaviors: Sequence[Atom], phi: Abstraction = RENAMING
) -> dict[Atom, list[Atom]]:
    """Each valid abstract behavior with its valid groundings, both sorted by str."""
    groups: dict[Atom, list[Atom]] = {}
    for behavior in sorted(valid_behaviors, key=str):
        groups.setdefault(phi.abstract_behavior(behavior, situation), []).append(behavior)
    return dict(sorted(groups.items(), key=lambda kv: str(kv[0])))


def _split(
    abstract_probs: Mapping[Atom, float], groups: Mapping[Atom, list[Atom]]
) -> dict[Atom, float]:
    out: dict[Atom, float] = {}
    for alpha, members in groups.items():
        share = abstract_probs.get(alpha, 0.0) / len(members)
        for behavior in members:
            out[behavior] = share
    return dict(sorted(out.items(), key=lambda kv: str(kv[0])))


class _Sampling:
    """``sample`` from ``probabilities`` with one uniform draw, in str order."""

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        raise NotImplementedError

    def sample(
        self, situation: Situation, valid_behaviors: Sequence[Atom], rng: np.random.Generator
    ) -> Atom:
        """Draw one valid ground behavior.

        Raises:
            ValueError: ``valid_behaviors`` is empty.
        """
        if not valid_behaviors:
            raise ValueError(f"no valid behavior to choose from in {situation}")
        probs = self.probabilities(situation, valid_behaviors)
        u = float(rng.random())
        total = 0.0
        last = None
        for behavior, p in probs.items():
            if p <= 0.0:
                continue
            total += p
            last = behavior
            if u < total:
                return behavior
        assert last is not None
        return last  # rounding left u just above the total


# ---------------------------------------------------------------------------
# canonical tables


Row = tuple[str, Situation, Mapping[Atom, float]]


def _checked_row(
    name: str,
    sigma: Situation,
    row: Mapping[Atom, float],
    fail: Callable[[str], Exception],
    vocabulary: Vocabulary | None,
) -> Situation:
    """φ(σ) after every check of one row; ``name`` is how the row is shown."""
    if not isinstance(sigma, Situation):
        raise fail(f"a key must be a Situation, found {type(sigma).__name__}")
    where = f"row {name!r}"
    constants = sigma.constants
    if constants:
        raise fail(f"{where}: abstract situation {sigma} has constants: {', '.join(constants)}")
    if vocabulary is not None:
        try:
            vocabulary.check_situation(sigma)
        except ValueError as exc:
            raise fail(f"{where}: {exc}") from None
    try:
        canon = abstract(sigma)
    except AbstractionError as exc:
        raise fail(f"{where}: {exc}") from None
    terms = {t for a in sigma.atoms for t in a.args}
    for alpha in row:
        if not isinstance(alpha, Atom):
            raise fail(f"{where}: a behavior must be an Atom, found {alpha!r}")
        if any(not is_variable(a) for a in alpha.args):
            raise fail(f"{where}: abstract behavior {alpha} has constants")
        if vocabulary is not None:
            try:
                vocabulary.check_behavior(alpha)
            except ValueError as exc:
                raise fail(f"{where}: {exc}") from None
        free = [v for v in dict.fromkeys(alpha.args) if v not in terms]
        fresh = [variable_name(len(terms) + i) for i in range(len(free))]
        if free != fresh:
            raise fail(
                f"{where}: behavior {alpha} has variable(s) {', '.join(free)} that the "
                f"situation does not have; an argument outside the situation is written "
                f"{', '.join(fresh)} (the next variable after the situation's)"
            )
    return canon


def _canonical(
    rows: Iterable[Row],
    fail: Callable[[str], Exception],
    merge: bool,
    vocabulary: Vocabulary | None = None,
) -> Table:
    """Rename keys canonically: σ to φ(σ), α to its canonical abstract behavior.

    ``merge`` sums entries that become the same α (policies); otherwise that is an
    error (Q values of one α cannot disagree). Each row is checked first
    (:func:`_checked_row`).
    """
    table: Table = {}
    origin: dict[Situation, str] = {}
    for name, sigma, row in rows:
        canon = _checked_row(name, sigma, row, fail, vocabulary)
        if canon in table:
            raise fail(f"rows {origin[canon]!r} and {name!r} are the same abstract situation")
        origin[canon] = name
        out: dict[Atom, float] = {}
        names: dict[Atom, Atom] = {}
        for alpha, value in row.items():
            key = abstract_behavior(alpha, sigma)
            if key in out and not merge:
                raise fail(f"row {name!r}: {names[key]} and {alpha} are the same abstract behavior")
            names.setdefault(key, alpha)
            out[key] = out.get(key, 0.0) + float(value)
        table[canon] = dict(sorted(out.items(), key=lambda kv: str(kv[0])))
    return dict(sorted(table.items(), key=lambda kv: str(kv[0])))


def _abstraction_of(metadata: Mapping[str, Any], fail: Callable[[str], Exception]) -> Abstraction:
    try:
        return get_abstraction(metadata.get("abstraction", RENAMING.name))
    except ValueError as exc:
        raise fail(f'metadata "abstraction": {exc}') from None


def _items(table: Mapping[Situation, Mapping[Atom, float]]) -> list[Row]:
    return [(str(sigma), sigma, row) for sigma, row in table.items()]


def _normalized(table: Table, fail: Callable[[str], Exception]) -> Table:
    out: Table = {}
    for sigma, row in table.items():
        if not row:
            raise fail(f"{sigma}: the row is empty")
        for alpha, p in row.items():
            if not math.isfinite(p) or p < 0.0 or p > 1.0 + _SUM_TOLERANCE:
                raise fail(f"{sigma}: probability of {alpha} is {p!r}, not in [0, 1]")
        total = sum(row.values())
        if abs(total - 1.0) > _SUM_TOLERANCE:
            raise fail(f"{sigma}: probabilities sum to {total!r}, not 1")
        out[sigma] = {alpha: p / total for alpha, p in row.items()}
    return out


def _parse_rows(body: Mapping[str, Any], path: Path, what: str) -> list[Row]:
    def fail(problem: str) -> PolicyFormatError:
        return PolicyFormatError(f"{path}: {problem}")

    if not body:
        raise fail("no rows (a table without any situation would act at random)")
    rows: list[Row] = []
    for key, row in body.items():
        try:
            sigma = Situation.parse(key)
        except ValueError as exc:
            raise fail(f"situation {key!r}: {str(exc).splitlines()[0]}") from None
        if not isinstance(row, dict):
            raise fail(f"situation {key!r}: expected an object, found {type(row).__name__}")
        parsed: dict[Atom, float] = {}
        for text, value in row.items():
            try:
                alpha = Atom.parse(text)
            except ValueError as exc:
                msg = str(exc).splitlines()[0]
                raise fail(f"situation {key!r}: behavior {text!r}: {msg}") from None
            parsed[alpha] = check_number(value, f"{what} of {text!r} in {key!r}", path)
        rows.append((key, sigma, parsed))
    return rows


def _dump(table: Mapping[Situation, Mapping[Atom, float]]) -> dict[str, dict[str, float]]:
    return {
        str(sigma): {str(a): float(v) for a, v in sorted(row.items(), key=lambda kv: str(kv[0]))}
        for sigma, row in sorted(table.items(), key=lambda kv: str(kv[0]))
    }


# ---------------------------------------------------------------------------
# AbstractPolicy


class AbstractPolicy(_Sampling):
    """A stochastic abstract policy π_ab(σ, α) = P(α | σ) as a table (paper, §2.2).

    In a ground situation s, σ = φ(s); the row of σ restricted to the abstract
    behaviors valid in s (those with a valid grounding) is renormalized, and each α's
    probability is split uniformly over its valid groundings. The default for a σ
    without a row, or whose row gives no mass to any valid α, is uniform over the
    valid abstract behaviors (ours: the paper leaves unseen σ open).

    Args:
        table: ``{σ: {α: p}}`` over abstract situations (no constants); each row sums
            to 1. Keys are renamed canonically, so any variable names work.
        metadata: free JSON-serializable data kept in the file (e.g. the config).
            Its ``"abstraction"`` names the φ (:mod:`wrra.relational.abstractions`)
            that maps ground situations onto the table's σ; ``"renaming"`` when
            absent.
        vocabulary: when given, every predicate and behavior must be one of its.

    Raises:
        ValueError: a key with constants, a probability outside [0, 1], a row that is
            empty or does not sum to 1, a behavior variable its situation lacks, an
            unknown name.
    """

    def __init__(
        self,
        table: Mapping[Situation, Mapping[Atom, float]],
        metadata: Mapping[str, Any] | None = None,
        vocabulary: Vocabulary | None = None,
    ) -> None:
        def fail(problem: str) -> ValueError:
            return ValueError(f"abstract policy: {problem}")

        canonical = _canonical(_items(table), fail, merge=True, vocabulary=vocabulary)
        self._table = _normalized(canonical, fail)
        self.metadata: dict[str, Any] = dict(metadata or {})
        self.abstraction = _abstraction_of(self.metadata, fail)

    @property
    def table(self) -> Table:
        """A copy of ``{σ: {α: p}}``, sorted by str."""
        return {sigma: dict(row) for sigma, row in self._table.items()}

    def __len__(self) -> int:
        return len(self._table)

    def __contains__(self, sigma: object) -> bool:
        return isinstance(sigma, Situation) and self.abstraction.abstract(sigma) in self._table

    def __eq__(self, other: object) -> bool:
        return isinstance(other, AbstractPolicy) and other._table == self._table

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"AbstractPolicy({len(self)} abstract situations)"

    def row(self, sigma: Situation) -> dict[Atom, float] | None:
        """The row of an abstract (or ground) situation, or ``None`` when unseen."""
        found = self._table.get(self.abstraction.abstract(sigma))
        return None if found is None else dict(found)

    def abstract_probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float] | None:
        """P(α | φ(s)) over the valid abstract behaviors, or ``None`` when the table
        has no row for φ(s) or its row gives no mass to any of them."""
        found = self._table.get(self.abstraction.abstract(situation))
        if found is None:
            return None
        groups = _valid_abstract(situation, valid_behaviors, self.abstraction)
        mass = {alpha: found.get(alpha, 0.0) for alpha in groups}
        total = sum(mass.values())
        if total <= 0.0:
            return None
        return {alpha: p / total for alpha, p in mass.items()}

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        """P(a | s) over the valid ground behaviors (sorted by str)."""
        groups = _valid_abstract(situation, valid_behaviors, self.abstraction)
        probs = self.abstract_probabilities(situation, valid_behaviors)
        if probs is None:
            probs = {alpha: 1.0 / len(groups) for alpha in groups}
        return _split(probs, groups)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the versioned JSON file atomically; returns the path."""
        payload = {
            "format": POLICY_FORMAT,
            "version": POLICY_VERSION,
            "policy": _dump(self._table),
            "metadata": self.metadata,
        }
        return write_json_atomic(path, payload)

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], vocabulary: Vocabulary | None = None
    ) -> AbstractPolicy:
        """Read a file written by :meth:`save`.

        Args:
            path: the file.
            vocabulary: the task's vocabulary; rows naming anything else are refused.
                Without it only the names' form is checked.

        Raises:
            FileNotFoundError: no such file.
            PolicyFormatError: an unreadable file, malformed content or a newer
                format version; the message names the file, the row and the problem.
        """
        path = Path(path)
        body, metadata = read_versioned(path, POLICY_FORMAT, POLICY_VERSION, "policy")
        rows = _parse_rows(body, path, "probability")

        def fail(problem: str) -> PolicyFormatError:
            return PolicyFormatError(f"{path}: {problem}")

        policy = cls.__new__(cls)
        canonical = _canonical(rows, fail, merge=True, vocabulary=vocabulary)
        policy._table = _normalized(canonical, fail)
        policy.abstraction = _abstraction_of(metadata, fail)
        policy.metadata = metadata
        return policy


def save_q_abstract(
    q_abstract: Mapping[Situation, Mapping[Atom, float]],
    path: str | os.PathLike[str],
    metadata: Mapping[str, Any] | None = None,
) -> Path:
    """Write Q_ab ``{σ: {α: value}}`` as versioned JSON (format ``wrra.q_abstract``)."""

    def fail(problem: str) -> ValueError:
        return ValueError(f"Q_ab: {problem}")

    table = _canonical(_items(q_abstract), fail, merge=False)
    for sigma, row in table.items():
        for alpha, value in row.items():
            if not math.isfinite(value):
                raise fail(f"{sigma}: value of {alpha} is {value!r}")
    payload = {
        "format": Q_ABSTRACT_FORMAT,
        "version": Q_ABSTRACT_VERSION,
        "q_abstract": _dump(table),
        "metadata": dict(metadata or {}),
    }
    return write_json_atomic(path, payload)


def read_q_abstract(
    path: str | os.PathLike[str], vocabulary: Vocabulary | None = None
) -> tuple[Table, dict[str, Any]]:
    """:func:`load_q_abstract` with the file's metadata."""
    path = Path(path)
    body, metadata = read_versioned(path, Q_ABSTRACT_FORMAT, Q_ABSTRACT_VERSION, "q_abstract")
    rows = _parse_rows(body, path, "value")

    def fail(problem: str) -> PolicyFormatError:
        return PolicyFormatError(f"{path}: {problem}")

    return _canonical(rows, fail, merge=False, vocabulary=vocabulary), metadata


def load_q_abstract(path: str | os.PathLike[str], vocabulary: Vocabulary | None = None) -> Table:
    """Read a file written by :func:`save_q_abstract` as ``{σ: {α: value}}``.

    The rows are checked as :meth:`AbstractPolicy.load` checks them.

    Raises:
        FileNotFoundError: no such file.
        PolicyFormatError: an unreadable file, malformed content or a newer format
            version.
    """
    return read_q_abstract(path, vocabulary)[0]


# ---------------------------------------------------------------------------
# RulePolicy


@dataclass(frozen=True, slots=True)
class Rule:
    """If ``pattern`` matches, do ``behavior`` (its variables bound by the match)."""

    pattern: Situation
    behavior: Atom

    @classmethod
    def parse(cls, pattern: str, behavior: str) -> Rule:
        return cls(Situation.parse(pattern), Atom.parse(behavior))

    def __str__(self) -> str:
        return f"{self.pattern} -> {self.behavior}"


class RulePolicy(_Sampling):
    """A hand-written generic abstract policy as ordered rules (the paper's form).

    The first rule whose pattern matches the situation (:func:`match`) and yields at
    least one valid ground behavior decides; its groundings share the probability
    uniformly (the paper's "randomly choose any one of the two doors"). When no rule
    applies, every valid behavior is equally likely.

    Args:
        rules: the ordered rules.
        vocabulary: when given, every rule must use only its names.

    Raises:
        ValueError: a rule naming something the vocabulary does not know, or whose
            behavior has a variable its pattern does not bind.

    >>> policy = RulePolicy([Rule.parse("holding(X) ∧ clear(Y)", "stack(X, Y)")])
    >>> s = Situation.parse("holding(a) ∧ clear(b) ∧ clear(c)")
    >>> valid = [Atom.parse(b) for b in ("stack(a, b)", "stack(a, c)", "putDown(a)")]
    >>> {str(b): p for b, p in policy.probabilities(s, valid).items()}
    {'putDown(a)': 0.0, 'stack(a, b)': 0.5, 'stack(a, c)': 0.5}
    """

    def __init__(self, rules: Sequence[Rule], vocabulary: Vocabulary | None = None) -> None:
        self.rules: tuple[Rule, ...] = tuple(rules)
        for rule in self.rules:
            bound = {t for a in rule.pattern.atoms for t in a.args}
            free = sorted({a for a in rule.behavior.args if is_variable(a)} - bound)
            if free:
                raise ValueError(f"rule {rule}: {', '.join(free)} is not bound by the pattern")
            if vocabulary is not None:
                try:
                    vocabulary.check_situation(rule.pattern)
                    vocabulary.check_behavior(rule.behavior)
                except ValueError as exc:
                    raise ValueError(f"rule {rule}: {exc}") from None

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self.rules)} rules)"

    def decide(
        self, situation: Situation, valid_behaviors: Sequence[Atom] | None = None
    ) -> tuple[Rule, tuple[Atom, ...]] | None:
        """The deciding rule and its behaviors (valid ones only, when given)."""
        allowed = None if valid_behaviors is None else set(valid_behaviors)
        for rule in self.rules:
            found = {rule.behavior.substitute(b) for b in match(rule.pattern, situation)}
            if allowed is not None:
                found &= allowed
            if found:
                return rule, tuple(sorted(found, key=str))
        return None

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        """P(a | s) over the valid ground behaviors (sorted by str)."""
        valid = sorted(valid_behaviors, key=str)
        decided = self.decide(situation, valid)
        chosen = decided[1] if decided is not None else tuple(valid)
        share = 1.0 / len(chosen) if chosen else 0.0
        return {b: (share if b in chosen else 0.0) for b in valid}

    def abstract_probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float] | None:
        """P(α | φ(s)) over the valid abstract behaviors, ``None`` if no rule applies."""
        decided = self.decide(situation, valid_behaviors)
        if decided is None:
            return None
        groups = _valid_abstract(situation, valid_behaviors)
        share = 1.0 / len(decided[1])
        out = dict.fromkeys(groups, 0.0)
        for behavior in decided[1]:
            out[abstract_behavior(behavior, situation)] += share
        return out

    def to_table(self, situations: Iterable[Situation]) -> AbstractPolicy:
        """The rules as a table over the abstract situations of ``situations``
        (ground or abstract); situations no rule covers get no row."""
        table: Table = {}
        for s in situations:
            sigma = abstract(s)
            decided = self.decide(sigma)
            if decided is None or sigma in table:
                continue
            alphas = [abstract_behavior(b, sigma) for b in decided[1]]
            table[sigma] = {a: alphas.count(a) / len(alphas) for a in set(alphas)}
        return AbstractPolicy(table, metadata={"source": type(self).__name__})


class RandomPolicy(_Sampling):
    """Every valid ground behavior equally likely (a baseline)."""

    def __repr__(self) -> str:
        return "RandomPolicy()"

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        valid = sorted(valid_behaviors, key=str)
        return {b: 1.0 / len(valid) for b in valid}
