"""The settings of the two-level SARSA learner, as one frozen dataclass."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from wrra.errors import ConfigError
from wrra.relational.abstractions import ABSTRACTIONS

__all__ = [
    "ABSTRACTIONS",
    "EXPLORATION_RULES",
    "GROUNDING_RULES",
    "GROUND_INIT_RULES",
    "GROUND_POLICIES",
    "POLICY_FORMS",
    "SarsaConfig",
]

POLICY_FORMS = ("softmax", "epsilon_soft")
GROUNDING_RULES = ("uniform", "ground_values")
GROUND_INIT_RULES = ("abstract", "constant")
EXPLORATION_RULES = ("abstract", "uniform")
GROUND_POLICIES = ("epsilon_greedy", "prior_softmax")


@dataclass(frozen=True)
class SarsaConfig:
    """Settings of :class:`~wrra.relational.sarsa.TwoLevelSarsa`.

    The paper (§2.2, after Koga et al.) fixes the structure: SARSA at two levels
    from the same experience, a stochastic abstract policy derived from Q_ab, and
    grounding of the chosen abstract behavior. The values below and the mixing
    schedule are ours; each is documented with its reason.

    Raises:
        ConfigError: a value of the wrong type or out of range (the message names
            the field).
    """

    alpha: float = 0.5
    """Step size of the ground table Q_g, in (0, 1]. Large because behaviors are
    nearly deterministic at the ground level."""

    alpha_abstract: float = 0.2
    """Step size of the abstract table Q_ab, in (0, 1]. Smaller than ``alpha``: an
    abstract situation aggregates ground situations with different outcomes."""

    gamma: float = 0.95
    """Discount factor, in [0, 1]."""

    epsilon: float = 0.2
    """Initial exploration rate of the ε-greedy choice on Q_g, in [0, 1]."""

    epsilon_decay: float = 0.98
    """Per-episode factor on ε, in (0, 1]: ε_e = max(epsilon_min, epsilon·decay^e)
    after e episodes learned by this agent."""

    epsilon_min: float = 0.01
    """Floor of the decayed ε, in [0, epsilon]."""

    policy_form: str = "softmax"
    """How π_ab(σ, ·) is derived from Q_ab over the abstract behaviors valid in s:
    ``"softmax"`` (∝ exp(Q_ab/temperature)) or ``"epsilon_soft"`` (1 − ε_ab on the
    greedy behaviors, ε_ab spread uniformly)."""

    temperature: float = 0.5
    """Softmax temperature of π_ab, > 0. Lower is greedier."""

    export_temperature: float = 0.25
    """Softmax temperature of the exported π_ab (``abstract_policy``, ``save``: the
    policy another house starts from), > 0; learning acts at ``temperature``. The
    rule: rewards are −1 per behavior, so a behavior whose Q_ab is one step worse
    than the best is exported with e^(−1/τ) of its probability; at τ = 0.25 that is
    e^−4 ≈ 1/55 (at 0.5, e^−2 ≈ 1/7, which left 10–15% of π_ab on wasteful
    behaviors), while behaviors within a fraction of a step of each other still
    share the mass, so a ground situation that recurs in several places does not
    lock the robot into one choice (at 0.1, and fully greedy, π_ab alone looped on
    some ``eval`` houses and failed every episode there). Default 0.25, measured
    zero-shot with the role φ (same run as ``abstraction``), success / SPL at 0.25
    against 0.5: ``eval`` 1.00 / 0.90 against 1.00 / 0.83, ``stress`` 0.88 / 0.40
    against 0.80 / 0.39, ``large`` 1.00 / 0.30 against 0.97 / 0.25, ``grid`` 0.93
    / 0.68 against 1.00 / 0.71, hand-written houses equal (ablation variant
    ``soft-export``)."""

    export_average: float = 0.0
    """Fraction f, in [0, 1), of the episodes of a ``learn`` call, the last ones,
    whose Q_ab is averaged for export: the exported π_ab and the saved Q_ab are
    the mean of Q_ab at the end of each of the last ⌈f·n⌉ of its n episodes
    (Polyak–Ruppert iterate averaging); ``0`` exports the final values. Why: with a
    constant step size (``alpha_abstract``) Q_ab keeps fluctuating around its
    values, by a standard deviation of 0.3 to 0.9 over the last 150 of 300 source
    episodes in an abstract situation of the navigation task where two behaviors
    are within a step of each other (the README names it); exported at
    ``export_temperature``, the final values of one seed put 0.97 on the one that
    leaves the situation as it was there, and π_ab alone looped until truncation.
    Averaged over the last quarter, that seed's values give the other one 0.77
    (the other two seeds: 0.40 and 0.98).
    Learning and acting use the current values either way. Default ``0``:
    measured with the transfer benchmark (``--sarsa export_average=0.25`` against
    the default; 3 seeds × 20 houses of each held-out
    family, ``"realistic"``, 30 episodes), π_ab alone gains on three families,
    success / SPL ``eval`` 0.99 / 0.66 against 0.97 / 0.66, ``stress`` 0.88 / 0.45
    against 0.84 / 0.43, ``grid`` 0.93 / 0.60 against 0.89 / 0.57, and holds on
    ``large`` (0.80 / 0.48 against 0.81 / 0.47); but transfer learning over the 30
    episodes stays where it was (``stress`` 0.94 / 0.55 against 0.93 / 0.54,
    ``grid`` 0.94 / 0.70 against 0.95 / 0.68, ``eval`` and ``large`` equal) and its
    first-episode success falls on ``stress`` (0.88 against 0.95) and ``large``
    (0.80 against 0.85). Ablation variant ``averaged-export``."""

    abstract_epsilon: float = 0.1
    """ε_ab of the ε-soft π_ab, in [0, 1]."""

    kappa: float = 10.0
    """Mixing schedule (ours): in a ground situation s visited n(s) times while
    learning, the action comes from π_ab with probability kappa / (kappa + n(s)),
    else ε-greedily from Q_g. So unseen situations follow the abstract policy, and
    the ground table takes over as it gains experience. ``0`` never uses π_ab
    (ground SARSA acting, two-level learning); ``math.inf`` always does."""

    transfer_kappa: float = 20.0
    """Blending of a starting (transferred) abstract policy π_0 with the learned
    one (ours): in σ after m(σ) abstract updates in this learner,
    π_ab = β·π_0 + (1 − β)·π_Q with β = transfer_kappa / (transfer_kappa + m(σ)).
    Where π_0 has no opinion on σ, π_ab = π_Q. ``math.inf`` keeps π_0 forever."""

    grounding: str = "uniform"
    """How an abstract behavior α chosen from π_ab becomes a ground one:
    ``"uniform"`` among its valid groundings (the paper's random choice of a door),
    or ``"ground_values"``: the grounding with the highest Q_g (ties uniform)."""

    abstraction: str = "roles"
    """φ, the map from ground to abstract situations, by name in
    :data:`~wrra.relational.abstractions.ABSTRACTIONS`: ``"roles"``
    (:mod:`wrra.relational.roles`: terms that play the same role become one
    variable, so a situation with three doors of a kind in view abstracts as with
    one, the paper's existential reading, and π_ab has a row for any number of
    doors) or ``"renaming"`` (:mod:`wrra.relational.abstraction`: one variable per
    term, situations equal only up to renaming). Default ``"roles"``: under the
    renaming φ a σ with more doors than the source houses showed has no row (a
    uniform choice) and a row met a few times stays near uniform, while the role φ
    carries what was learned with one door to nine. Measured zero-shot (π_ab alone,
    source 300 episodes on 40 ``train`` houses, seed 0, houses 0–3 of each family,
    10 episodes each, exported at ``export_temperature`` 0.25), success / SPL, roles
    against renaming: ``eval`` 1.00 / 0.90 against 0.97 / 0.75, ``stress`` 0.88 /
    0.40 against 0.57 / 0.23, ``large`` 1.00 / 0.30 against 0.65 / 0.17, ``grid``
    0.93 / 0.68 against 0.75 / 0.48, the ranch 1.00 / 1.00 against 0.80 / 0.35, the
    3 × 3 grid 1.00 / 0.99 against 0.70 / 0.70 (ablation variant
    ``renaming-phi``: ``wrra bench learning --ablation --variants default
    renaming-phi soft-export renaming-fallback --seeds 1 --eval-houses 4``).
    Before the belief atoms and the current perception, the two were mixed and
    renaming was the default."""

    ground_init: str = "abstract"
    """Initial value of a ground pair (s, a), fixed for every valid a when the
    learner first acts in s while learning: ``"abstract"``, Q_ab(φ(s), α) of its
    abstract pair at that time when that has a value (learned, or transferred),
    else ``q_init``; or ``"constant"``, always ``q_init``. Default
    ``"abstract"``: a new house starts its ground table from what was transferred,
    so when the ground level takes over it acts as π_ab's best behaviors did
    instead of trying every untried pair first (Koga et al.'s use of the abstract
    level to speed up the ground one). Measured with the role φ (3 seeds, 4 ``eval`` houses):
    transfer SPL 0.77 / 0.75 in episodes 6–15 against 0.66 / 0.66 with
    ``"constant"``, and 0.89–1.00 against 0.60–0.86 per window on the 3 × 3 grid.
    Without an abstract level, ``q_init``."""

    exploration: str = "abstract"
    """Where the ε-part of the ground level's ε-greedy choice draws from:
    ``"abstract"``, π_ab grounded (as the abstract level would act); or
    ``"uniform"`` over the valid behaviors. Default ``"abstract"``: exploration
    guided by the abstract policy (Koga et al.) tries behaviors that worked
    elsewhere, not ones known to waste steps. Measured with the role φ (3 seeds): transfer SPL
    0.91 against 0.86 in episodes 26–30 on 4 ``eval`` houses, worst 5-episode
    success 0.80 against 0.67 on the ranch. Without an abstract level, uniform."""

    ground_policy: str = "epsilon_greedy"
    """The ground level's exploiting choice in s: ``"epsilon_greedy"``, argmax Q_g
    (ties uniform); or ``"prior_softmax"``, π_ab grounded and reweighted by the
    ground values, P(a) ∝ π_ab(a | s)·exp(Q_g(s, a) / ground_temperature), the
    policy that maximizes E[Q_g] − τ·KL(P ‖ π_ab). Either way mixed with ε of
    exploration (``exploration``). The second keeps the transferred policy where
    the ground values do not tell the behaviors apart and departs from it as far
    as they do; it stays stochastic, so a ground situation seen in several places
    of a house (situations do not name places) cannot lock the robot into a loop.
    Default ``"epsilon_greedy"``: in the transfer study (``wrra bench learning
    --ablation``, variant ``prior-softmax-ground``; 1 seed, houses 100–102 of each
    held-out family) the tilt kept transfer on the hand-written 3 × 3 grid from
    falling late (SPL of episodes 26–30: 1.00 against 0.65) but held the learner
    near π_ab where π_ab was poor: 0.51 against 0.80 on ``large``, 0.63 against
    0.76 on ``stress``, about equal on ``eval`` (0.86 / 0.82) and ``grid`` (0.61 /
    0.62). Measured again with the role φ and the export at 0.25 (``wrra bench
    learning --ablation --variants default prior-softmax-ground --seeds 1
    --eval-houses 4``, houses 0–3), SPL of episodes 21–30 with the tilt against
    without: ``large`` 0.47 against 0.33, the 3 × 3 grid 0.99 against 0.94, but
    ``stress`` 0.47 against 0.53, ``grid`` 0.73 against 0.79, ``eval`` 0.96 against
    0.98; and, acting so during source training, its π_ab alone was worse on
    ``stress`` (0.70 / 0.26 against 0.88 / 0.40). Without an abstract level,
    ``"epsilon_greedy"``."""

    ground_temperature: float = 0.5
    """τ of ``ground_policy = "prior_softmax"``, > 0: how far a difference of
    ground values moves the choice away from π_ab."""

    q_init: float = 0.0
    """Initial Q_g value of pairs that get no value from ``ground_init``. With −1
    per behavior, 0 is optimistic and drives ground exploration; kept at 0 so
    ground SARSA alone (``use_abstract=False``) explores as before."""

    q_abstract_init: float = -5.0
    """Initial Q_ab value of unseen pairs. Not 0: against −1 per behavior, 0 is
    optimistic, so π_ab (a softmax of Q_ab) and the exported policy favoured
    abstract behaviors never tried over ones that worked. −5 is below the value
    of any behavior on a route to the target of a house the size of ours (about
    +3 to +9) and above a failed episode's (about −15 to −60), so an untried α is
    still tried before one known to fail. Measured with the role φ (3 seeds), π_ab alone,
    success / SPL: 0.95 / 0.65 against 0.88 / 0.56 with 0 on 4 ``eval`` houses,
    1.00 / 0.98 against 0.63 / 0.55 on the grid, 0.93 / 0.50 against 0.57 / 0.35
    on the ranch."""

    prior_fallback: float = 0.0
    """k of :class:`~wrra.relational.fallback.CoarseFallback`, >= 0: a transferred
    π_0 over the renaming φ, saved with source visits, has each row shrunk toward
    the mean row of its role pattern, P = (v·P_σ + k·P_ρ) / (v + k) with v the
    row's source visits, so a σ met rarely (or never) in the source acts as the
    situations that differ from it only in how many terms play each role. It does
    nothing to a policy over the role φ (the default ``abstraction``), so the
    default is ``0``; with ``abstraction="renaming"`` k = 10 is the choice.
    Measured zero-shot with the renaming φ (ablation variants
    ``renaming-fallback`` against ``renaming-phi``, same run as ``abstraction``),
    success / SPL with k = 10 against 0: ``stress`` 0.78 / 0.34 against 0.57 /
    0.23, ``large`` 0.75 / 0.21 against 0.65 / 0.17, ``grid`` 0.80 / 0.49 against
    0.75 / 0.48, the ranch 1.00 / 0.76 against 0.80 / 0.35, ``eval`` 0.97 / 0.73
    against 0.97 / 0.75, the 3 × 3 grid 0.70 / 0.64 against 0.70 / 0.70; still
    below the role φ on every family."""

    stall_guard: bool = False
    """When acting without learning (``evaluate``: π_ab alone, or a learned policy
    run as it is): a behavior after which the ground situation is the same as
    before it is not chosen again at once; the next choice is drawn from the
    policy over the other valid behaviors (when there is one). Why: situations do
    not say what was just tried, so a stochastic π_ab that puts most of its mass on
    a behavior that changes nothing there (in the navigation task: exploring a room
    already explored, driving to the door it stands at) repeats it until
    truncation.
    Learning is unchanged either way (a learner's own values see the stall).
    Default ``False``, because every published benchmark figure was measured
    without it; measured with ``wrra bench transfer --sarsa stall_guard=true
    --methods two-level-zero-shot`` (3 seeds × 20 houses per held-out family,
    ``"realistic"``, 30 episodes), π_ab alone success / SPL with the guard against
    without: ``eval`` 0.99 / 0.68 against 0.97 / 0.66, ``stress`` 0.92 / 0.45
    against 0.84 / 0.43, ``large`` 0.85 / 0.49 against 0.81 / 0.47, ``grid`` 0.96
    / 0.60 against 0.89 / 0.57 (the README has the table)."""

    use_abstract: bool = True
    """False gives plain ground SARSA (no Q_ab, no π_ab), for comparison."""

    seed: int = 0
    """Seed of the learner's generator and the base of the env reset seeds (episode
    i resets with ``seed + i`` unless ``learn`` is given seeds)."""

    def __post_init__(self) -> None:
        def fail(name: str, why: str) -> ConfigError:
            return ConfigError(f"SarsaConfig.{name} = {getattr(self, name)!r}: {why}")

        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in ("float", float):
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise fail(f.name, "expected a number")
                if math.isnan(value):
                    raise fail(f.name, "is NaN")
        for name in ("use_abstract", "stall_guard"):
            if not isinstance(getattr(self, name), bool):
                raise fail(name, "expected True or False")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise fail("seed", "expected a non-negative integer")

        def in_range(name: str, lo: float, hi: float, lo_open: bool = False) -> None:
            v = getattr(self, name)
            if not (lo < v <= hi if lo_open else lo <= v <= hi):
                left = "(" if lo_open else "["
                raise fail(name, f"must be in {left}{lo}, {hi}]")

        in_range("alpha", 0.0, 1.0, lo_open=True)
        in_range("alpha_abstract", 0.0, 1.0, lo_open=True)
        in_range("gamma", 0.0, 1.0)
        in_range("epsilon", 0.0, 1.0)
        in_range("epsilon_decay", 0.0, 1.0, lo_open=True)
        in_range("epsilon_min", 0.0, self.epsilon)
        in_range("abstract_epsilon", 0.0, 1.0)
        if self.policy_form not in POLICY_FORMS:
            raise fail("policy_form", f"expected one of {', '.join(POLICY_FORMS)}")
        for name, allowed in (
            ("grounding", GROUNDING_RULES),
            ("abstraction", tuple(ABSTRACTIONS)),
            ("ground_init", GROUND_INIT_RULES),
            ("exploration", EXPLORATION_RULES),
            ("ground_policy", GROUND_POLICIES),
        ):
            if getattr(self, name) not in allowed:
                raise fail(name, f"expected one of {', '.join(allowed)}")
        for name in ("temperature", "export_temperature", "ground_temperature"):
            if not (0.0 < getattr(self, name) < math.inf):
                raise fail(name, "must be positive and finite")
        if not (0.0 <= self.export_average < 1.0):
            raise fail("export_average", "must be in [0, 1)")
        if not (0.0 <= self.prior_fallback < math.inf):
            raise fail("prior_fallback", "must be >= 0 and finite")
        for name in ("kappa", "transfer_kappa"):
            if getattr(self, name) < 0.0:
                raise fail(name, "must be >= 0 (math.inf allowed)")
        for name in ("q_init", "q_abstract_init"):
            if not math.isfinite(getattr(self, name)):
                raise fail(name, "must be finite")

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-friendly dict (infinite kappas as the string "inf")."""
        return {k: ("inf" if v == math.inf else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SarsaConfig:
        """Build from a mapping, e.g. read from JSON; "inf" is accepted for kappas.

        Raises:
            ConfigError: an unknown field or a bad value.
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            names = ", ".join(sorted(known))
            raise ConfigError(f"SarsaConfig: unknown field(s) {', '.join(unknown)}; known: {names}")
        values = dict(data)
        for name in ("kappa", "transfer_kappa"):
            if values.get(name) == "inf":
                values[name] = math.inf
        return cls(**values)
