"""A transferred π_ab whose thinly supported rows lean on a coarser abstraction.

A policy learned under the renaming φ has one row per σ met in the source houses,
but many rows were met only a few times (a room with two visited doors in view, a
hallway with three unvisited ones), and a σ never met has no row at all. Such rows
are close to uniform although the source experience says what to do in the
situations that differ from them only in how many terms play each role.

:class:`CoarseFallback` shrinks each row toward the role abstraction
(:mod:`wrra.relational.roles`, one variable per role): in a ground situation s with
σ = φ(s) met v(σ) times in the source and ρ = φ_roles(s),

    P(a | s) = (v(σ)·P_σ(a) + k·P_ρ(a)) / (v(σ) + k),

where P_σ is the policy's own row (grounded as :class:`AbstractPolicy` does) and P_ρ
is the visit-weighted mean of the rows of every σ' with φ_roles(σ') = ρ, mapped onto
the role behaviors and split uniformly over their valid groundings. So an unseen σ
acts as the situations of its role pattern did, a row met thousands of times keeps
its own probabilities, and k (``SarsaConfig.prior_fallback``) is the number of
source visits at which a row's own experience weighs as much as its pattern's.
Both φ are invariant under renaming and ground only to valid behaviors, so the
blend is too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from wrra.relational.abstractions import ROLES, Abstraction
from wrra.relational.logic import Atom, Situation
from wrra.relational.policy import AbstractPolicy, AbstractPolicyLike, _Sampling, _valid_abstract

__all__ = ["CoarseFallback", "source_visits", "with_fallback"]


def source_visits(policy: AbstractPolicy) -> dict[Situation, int]:
    """v(σ) per row of ``policy``: its metadata's ``"visits"`` (written by
    ``TwoLevelSarsa.abstract_policy``), keyed canonically; rows without an entry
    count 0.

    Raises:
        ValueError: a visits entry that is not a non-negative integer.
    """
    found = policy.metadata.get("visits") or {}
    if not isinstance(found, Mapping):
        raise ValueError(f"policy metadata: visits must be a mapping, got {found!r}")
    out: dict[Situation, int] = {}
    for key, n in found.items():
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"policy metadata: visits of {key} = {n!r}, expected an integer >= 0")
        sigma = policy.abstraction.abstract(Situation.parse(key))
        out[sigma] = out.get(sigma, 0) + n
    return out


class CoarseFallback(_Sampling):
    """``policy`` with its rows shrunk toward the role pattern's (module docstring).

    Args:
        policy: a transferred abstract policy with ``"visits"`` in its metadata.
        strength: k > 0, the source visits at which a row's own experience weighs as
            much as its role pattern's.
        coarse: the coarser φ (the role abstraction).

    Raises:
        ValueError: ``strength`` not positive, or malformed visits.
    """

    def __init__(
        self, policy: AbstractPolicy, strength: float, coarse: Abstraction = ROLES
    ) -> None:
        if not strength > 0.0:
            raise ValueError(f"CoarseFallback: strength must be > 0, got {strength!r}")
        self.policy = policy
        self.strength = float(strength)
        self.coarse = coarse
        self.visits = source_visits(policy)
        mass: dict[Situation, dict[Atom, float]] = {}
        for sigma, row in policy.table.items():
            v = self.visits.get(sigma, 0)
            if v == 0:
                continue
            rho = coarse.abstract(sigma)
            target = mass.setdefault(rho, {})
            for alpha, p in row.items():
                beta = coarse.abstract_behavior(alpha, sigma)
                target[beta] = target.get(beta, 0.0) + v * p
        self.patterns: dict[Situation, dict[Atom, float]] = {}
        for rho, row in mass.items():
            total = sum(row.values())
            if total > 0.0:
                self.patterns[rho] = {beta: x / total for beta, x in row.items()}

    def __repr__(self) -> str:
        return f"CoarseFallback({self.policy!r}, strength={self.strength:g})"

    def _pattern(self, s: Situation, valid: Sequence[Atom]) -> dict[Atom, float] | None:
        """P_ρ over the valid ground behaviors, or None where the pattern is unseen
        or gives no mass to any valid behavior."""
        row = self.patterns.get(self.coarse.abstract(s))
        if row is None:
            return None
        groups = _valid_abstract(s, valid, self.coarse)
        total = sum(row.get(beta, 0.0) for beta in groups)
        if total <= 0.0:
            return None
        out: dict[Atom, float] = {}
        for beta, members in groups.items():
            for a in members:
                out[a] = row.get(beta, 0.0) / total / len(members)
        return out

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        """P(a | s) over the valid ground behaviors (sorted by str)."""
        own = self.policy.probabilities(situation, valid_behaviors)
        pattern = self._pattern(situation, valid_behaviors)
        if pattern is None:
            return own
        has_row = self.policy.abstract_probabilities(situation, valid_behaviors) is not None
        v = self.visits.get(self.policy.abstraction.abstract(situation), 0) if has_row else 0
        k = self.strength
        return {a: (v * p + k * pattern.get(a, 0.0)) / (v + k) for a, p in own.items()}

    def abstract_probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float] | None:
        """P(α | φ(s)) over the valid abstract behaviors of the policy's φ, or None
        where neither the row nor its role pattern has an opinion."""
        if (
            self.policy.abstract_probabilities(situation, valid_behaviors) is None
            and self._pattern(situation, valid_behaviors) is None
        ):
            return None
        probs = self.probabilities(situation, valid_behaviors)
        phi = self.policy.abstraction
        out = dict.fromkeys(_valid_abstract(situation, valid_behaviors, phi), 0.0)
        for a, p in probs.items():
            out[phi.abstract_behavior(a, situation)] += p
        return out


def with_fallback(policy: AbstractPolicyLike, strength: float) -> AbstractPolicyLike:
    """``policy`` wrapped in :class:`CoarseFallback` when that can change anything:
    ``strength`` > 0, an :class:`AbstractPolicy` over a finer φ than the role one,
    with source visits in its metadata; else ``policy`` itself."""
    if (
        strength > 0.0
        and isinstance(policy, AbstractPolicy)
        and policy.abstraction.name != ROLES.name
        and policy.metadata.get("visits")
    ):
        return CoarseFallback(policy, strength)
    return policy
