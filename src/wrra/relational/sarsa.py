"""Two-level SARSA: a ground and an abstract policy learned from the same experience.

The paper's part (§2.2, after Koga et al.): a ground table Q_g(s, a) over ground
situations and behaviors and an abstract table Q_ab(σ, α) over their abstractions
are both updated on-policy, SARSA on ⟨s_t, a_t, r_t, s_t+1, a_t+1⟩ and on
⟨σ_t, α_t, r_t, σ_t+1, α_t+1⟩ with σ = φ(s) and α the abstract behavior of a in s.
A stochastic abstract policy π_ab(σ, α) = P(α | σ) is derived from Q_ab; acting from
it samples α and grounds it, a = grounding(α, s). A transferred π_ab starts the
learner in a new house with an empty ground table.

The module reads top to bottom as the algorithm runs:

1. φ (``SarsaConfig.abstraction``, :mod:`wrra.relational.abstractions`): the
   renaming abstraction, or the role one, where terms of one role share a variable.
2. ``_policy(s, valid)``: the learner's whole acting rule, as two distributions
   over the valid ground behaviors and the probability of using the first:
   - the abstract level, with probability w = kappa / (kappa + n(s)), n(s) the
     times the learner acted in s while learning: π_ab(σ, α), a softmax or ε-soft
     of Q_ab over the abstract behaviors valid in s, blended with a starting
     policy π_0 as β·π_0 + (1 − β)·π_Q with β = transfer_kappa / (transfer_kappa
     + m(σ)), m(σ) the abstract updates at σ; α grounded uniformly or by Q_g;
   - the ground level otherwise: ε-greedy on Q_g, or π_ab grounded and tilted by
     exp(Q_g / τ) (``ground_policy``), its ε-part drawn from π_ab grounded (or
     uniformly, ``exploration``).
   ``act`` samples from it (level first, then behavior), ``probabilities`` returns
   the mixture, and greedy acting is the same function with ε = 0, π_ab's most
   likely α and the level of larger weight (ties at random).
3. ``observe``: the SARSA updates of both tables. The ground pairs of a situation
   get their initial values when the learner first acts there while learning:
   their abstract pairs' values at that time (``ground_init``). Truncation
   bootstraps from the action the policy would take next (a time limit is not a
   terminal state); termination does not bootstrap. ε decays per episode.
4. Episodes (``learn``, ``evaluate``), inspection and export. The exported π_ab is
   the softmax of Q_ab at ``export_temperature`` (greedier than acting's
   ``temperature``), of Q_ab averaged over the last episodes of learning with
   ``export_average`` > 0; a transferred π_0 over the renaming φ can lean on its role
   patterns where it was seen rarely (``prior_fallback``, :mod:`wrra.relational.fallback`).
   :meth:`~TwoLevelSarsa.save` writes π_ab and Q_ab with one shared ``run_id``, and
   :meth:`~TwoLevelSarsa.from_transfer` refuses a pair whose ids differ.

All randomness comes from the learner's seeded generator; behaviors are sorted by
str before any draw.
"""

from __future__ import annotations

import math
import os
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wrra.errors import ConfigError, PolicyFormatError
from wrra.relational.abstractions import Abstraction, get_abstraction
from wrra.relational.config import SarsaConfig
from wrra.relational.fallback import with_fallback
from wrra.relational.logic import Atom, Situation
from wrra.relational.policy import (
    RUN_ID,
    AbstractPolicy,
    AbstractPolicyLike,
    _canonical,
    _items,
    read_q_abstract,
    save_q_abstract,
)
from wrra.relational.records import EpisodeRecord
from wrra.relational.stall import unstalled
from wrra.relational.vocabulary import Vocabulary

__all__ = ["Decision", "TwoLevelSarsa"]

Key = tuple[Situation, Atom]


def _ratio(kappa: float, n: int) -> float:
    """kappa / (kappa + n), with 0 for kappa = 0 and 1 for kappa = inf."""
    if kappa == 0.0:
        return 0.0
    if kappa == math.inf:
        return 1.0
    return kappa / (kappa + n)


def _argmax_share(values: Sequence[float]) -> list[float]:
    """1 on the maximum of ``values``, shared among ties."""
    top = max(values)
    ties = sum(v == top for v in values)
    return [1.0 / ties if v == top else 0.0 for v in values]


@dataclass(frozen=True, slots=True)
class Decision:
    """What the learner does in one situation: with probability ``abstract_weight``
    the abstract level acts and draws from ``abstract``, else the ground level
    draws from ``ground``; both are over ``behaviors`` (sorted by str)."""

    behaviors: tuple[Atom, ...]
    abstract_weight: float
    abstract: tuple[float, ...]
    ground: tuple[float, ...]

    def probabilities(self) -> dict[Atom, float]:
        """P(a | s) = w·P_ab(a) + (1 − w)·P_g(a)."""
        w = self.abstract_weight
        return {
            b: w * pa + (1.0 - w) * pg
            for b, pa, pg in zip(self.behaviors, self.abstract, self.ground, strict=True)
        }


class TwoLevelSarsa:
    """Tabular SARSA at the ground and the abstract level at once.

    Args:
        config: the settings; defaults when omitted.
        abstract_policy: a starting abstract policy π_0 (an :class:`AbstractPolicy`
            loaded from a source task, or a :class:`RulePolicy` such as the paper's
            rules); blended with the learned π_ab as described in the module
            docstring. Its φ may differ from the learner's: its probabilities of the
            ground behaviors are summed over each abstract behavior's groundings.
        q_abstract: a starting Q_ab ``{σ: {α: value}}`` (e.g. from
            ``load_q_abstract``), keyed with the configured φ.

    Raises:
        ConfigError: a starting abstract policy or Q_ab with ``use_abstract=False``.
        TypeError: ``abstract_policy`` has no ``abstract_probabilities``.

    Example:
        >>> agent = TwoLevelSarsa(SarsaConfig(seed=1))
        >>> s = Situation.parse("holding(a) ∧ clear(b)")
        >>> str(agent.act(s, [Atom.parse("stack(a, b)")]))
        'stack(a, b)'
        >>> agent.last_level
        'abstract'
    """

    def __init__(
        self,
        config: SarsaConfig | None = None,
        abstract_policy: AbstractPolicyLike | None = None,
        q_abstract: Mapping[Situation, Mapping[Atom, float]] | None = None,
    ) -> None:
        self.config = config = config or SarsaConfig()
        if not isinstance(config, SarsaConfig):
            raise TypeError(f"config must be a SarsaConfig, got {type(config).__name__}")
        if not config.use_abstract and (abstract_policy is not None or q_abstract):
            raise ConfigError(
                "SarsaConfig.use_abstract = False: a starting abstract policy or Q_ab "
                "would be ignored"
            )
        if abstract_policy is not None and not isinstance(abstract_policy, AbstractPolicyLike):
            raise TypeError(
                f"abstract_policy needs abstract_probabilities(); got {abstract_policy!r}"
            )
        self.phi: Abstraction = get_abstraction(config.abstraction)  # φ of the abstract level
        self.q_ground: dict[Key, float] = {}  # Q_g(s, a) of the situations met while learning
        self.q_abstract: dict[Key, float] = {}  # Q_ab(σ, α), updated or loaded
        self.n_ground: dict[Situation, int] = {}  # n(s): times acted in s while learning
        self.n_abstract: dict[Situation, int] = {}  # m(σ): abstract updates at σ
        # Sums and counts of Q_ab at the ends of the averaged episodes (export_average).
        self._q_sums: dict[Key, float] = {}
        self._q_counts: dict[Key, int] = {}
        self._average_from = 0  # the first averaged episode of the current learn call
        # Rows seen rarely in the source lean on their role pattern (fallback.py).
        self.prior = (
            None
            if abstract_policy is None
            else with_fallback(abstract_policy, config.prior_fallback)
        )
        # π_0's row per (s, valid behaviors), normalized over the valid α; None: no opinion.
        self._prior_rows: dict[tuple[Situation, tuple[Atom, ...]], dict[Atom, float] | None] = {}
        self._met: dict[Situation, set[Atom]] = {}  # σ -> abstract behaviors found valid
        self.rng = np.random.default_rng(config.seed)
        self.epsilon = config.epsilon
        self.episodes_done = 0
        self.last_level: str | None = None
        self._current: tuple[Situation, Atom] | None = None  # (s_t, a_t) of the episode
        self._trace: list[tuple[Atom, bool]] = []  # (behavior, chosen by π_ab)
        if q_abstract:
            self._load_q_abstract(q_abstract)

    @classmethod
    def from_transfer(
        cls,
        config: SarsaConfig | None,
        policy_path: str | os.PathLike[str],
        q_abstract_path: str | os.PathLike[str] | None = None,
        *,
        vocabulary: Vocabulary | None = None,
    ) -> TwoLevelSarsa:
        """A learner for a new task: the saved π_ab (and optionally Q_ab) as its start,
        an empty ground table.

        The two files must come from one :meth:`save` (the same ``run_id`` in their
        metadata), so a policy and a value table of different runs are never mixed.

        Args:
            config: the learner's settings.
            policy_path: a policy file written by :meth:`save`.
            q_abstract_path: its Q_ab file, optional.
            vocabulary: the task's vocabulary; rows naming anything else are refused.

        Raises:
            FileNotFoundError: a missing file.
            PolicyFormatError: a malformed file, or files of different runs.
            ConfigError: a Q_ab over another φ than ``config``'s.
        """
        policy = AbstractPolicy.load(policy_path, vocabulary=vocabulary)
        q_ab = None
        if q_abstract_path is not None:
            q_ab, q_meta = read_q_abstract(q_abstract_path, vocabulary=vocabulary)
            policy_run, q_run = policy.metadata.get(RUN_ID), q_meta.get(RUN_ID)
            if policy_run != q_run:
                raise PolicyFormatError(
                    f"{q_abstract_path}: saved by run {q_run or '(none)'}, but {policy_path} "
                    f"by run {policy_run or '(none)'}; a policy and a Q_ab file must be "
                    "saved together"
                )
            wanted = (config or SarsaConfig()).abstraction
            # Files written before φ was selectable used the renaming φ.
            found = q_meta.get("abstraction", "renaming")
            if found != wanted:
                raise ConfigError(
                    f"{q_abstract_path}: Q_ab over the {found!r} abstraction, but "
                    f"SarsaConfig.abstraction = {wanted!r}"
                )
        return cls(config, abstract_policy=policy, q_abstract=q_ab)

    def _load_q_abstract(self, table: Mapping[Situation, Mapping[Atom, float]]) -> None:
        def fail(problem: str) -> ValueError:
            return ValueError(f"q_abstract: {problem}")

        for sigma, row in _canonical(_items(table), fail, merge=False).items():
            for alpha, value in row.items():
                if not math.isfinite(value):
                    raise fail(f"{sigma}: value of {alpha} is {value!r}")
                self.q_abstract[(sigma, alpha)] = value

    # --- 2. the policy ----------------------------------------------------------

    def _q_ab(
        self, sigma: Situation, alpha: Atom, table: Mapping[Key, float] | None = None
    ) -> float:
        q = self.q_abstract if table is None else table
        return q.get((sigma, alpha), self.config.q_abstract_init)

    def _initial_q_g(self, s: Situation, a: Atom) -> float:
        cfg = self.config
        if cfg.use_abstract and cfg.ground_init == "abstract":
            key = (self.phi.abstract(s), self.phi.abstract_behavior(a, s))
            return self.q_abstract.get(key, cfg.q_init)
        return cfg.q_init

    def _q_g(self, s: Situation, a: Atom) -> float:
        value = self.q_ground.get((s, a))
        return self._initial_q_g(s, a) if value is None else value

    def _meet(self, s: Situation, valid: Sequence[Atom]) -> None:
        """Fix the initial Q_g of every valid pair of ``s`` the first time the
        learner acts there while learning. All at once, so the groundings of one α
        start equal and one failing does not drag its untried siblings down."""
        for a in valid:
            if (s, a) not in self.q_ground:
                self.q_ground[(s, a)] = self._initial_q_g(s, a)

    def _prior_row(self, s: Situation, behaviors: tuple[Atom, ...]) -> dict[Atom, float] | None:
        """π_0 over the valid abstract behaviors of ``s``, or None where π_0 has no
        opinion. π_0's probabilities of the ground behaviors are summed over each
        abstract behavior's groundings, so π_0 may use another φ than the learner."""
        key = (s, behaviors)
        if key not in self._prior_rows:
            row = None
            prior = self.prior
            if prior is not None and prior.abstract_probabilities(s, behaviors):
                ground = prior.probabilities(s, behaviors)  # type: ignore[attr-defined]
                mass: dict[Atom, float] = {}
                for a in behaviors:
                    alpha = self.phi.abstract_behavior(a, s)
                    mass[alpha] = mass.get(alpha, 0.0) + float(ground.get(a, 0.0))
                total = sum(mass.values())
                row = {alpha: p / total for alpha, p in mass.items()} if total > 0 else None
            self._prior_rows[key] = row
        return self._prior_rows[key]

    def _pi_ab(
        self,
        sigma: Situation,
        alphas: Sequence[Atom],
        prior: Mapping[Atom, float] | None,
        temperature: float | None = None,
        table: Mapping[Key, float] | None = None,
    ) -> list[float]:
        """π_ab(σ, ·) over ``alphas``: the learned softmax (at ``temperature``, the
        configured one when None) or ε-soft of Q_ab (or of ``table``), blended with
        the starting policy's row when there is one."""
        cfg = self.config
        tau = cfg.temperature if temperature is None else temperature
        qs = [self._q_ab(sigma, alpha, table) for alpha in alphas]
        if cfg.policy_form == "softmax":
            top = max(qs)
            weights = [math.exp((q - top) / tau) for q in qs]
            total = sum(weights)
            probs = [x / total for x in weights]
        else:
            eps = cfg.abstract_epsilon
            probs = [eps / len(qs) + (1.0 - eps) * g for g in _argmax_share(qs)]
        if prior is not None:
            beta = _ratio(cfg.transfer_kappa, self.n_abstract.get(sigma, 0))
            probs = [
                beta * prior.get(alpha, 0.0) + (1.0 - beta) * p
                for alpha, p in zip(alphas, probs, strict=True)
            ]
        return probs

    def _policy(self, s: Situation, valid: Sequence[Atom], greedy: bool = False) -> Decision:
        """The acting rule in ``s`` (see the module docstring)."""
        if not isinstance(s, Situation):
            raise TypeError(f"expected a Situation, got {type(s).__name__}")
        behaviors = tuple(sorted(set(valid), key=str))
        if not behaviors:
            raise ValueError(f"no valid behavior in {s}")
        if not all(isinstance(a, Atom) for a in behaviors):
            raise TypeError(f"valid behaviors are Atoms, got {list(behaviors)!r} in {s}")
        cfg = self.config
        n = len(behaviors)
        qg = [self._q_g(s, a) for a in behaviors]
        if not cfg.use_abstract:
            weight, p_ab = 0.0, [1.0 / n] * n
        else:
            sigma = self.phi.abstract(s)
            alpha_of = [self.phi.abstract_behavior(a, s) for a in behaviors]
            alphas = sorted(set(alpha_of), key=str)
            self._met.setdefault(sigma, set()).update(alphas)
            pi = self._pi_ab(sigma, alphas, self._prior_row(s, behaviors))
            p_ab = self._grounded(pi, alphas, alpha_of, qg)
            weight = _ratio(cfg.kappa, self.n_ground.get(s, 0))
        # The ground level's choice: argmax Q_g, or π_ab grounded and reweighted by
        # exp(Q_g / τ) (``ground_policy``); its ε-part explores.
        if cfg.use_abstract and cfg.ground_policy == "prior_softmax":
            top = max(qg)
            tau = cfg.ground_temperature
            tilted = [p * math.exp((q - top) / tau) for p, q in zip(p_ab, qg, strict=True)]
            total = sum(tilted)
            exploit = [x / total for x in tilted] if total > 0.0 else _argmax_share(qg)
        else:
            exploit = _argmax_share(qg)
        if greedy:
            exploit = _argmax_share(exploit)
            if cfg.use_abstract:
                p_ab = self._grounded(_argmax_share(pi), alphas, alpha_of, qg)
                weight = 1.0 if weight >= 0.5 else 0.0
        eps = 0.0 if greedy else self.epsilon
        explore = p_ab if cfg.use_abstract and cfg.exploration == "abstract" else [1.0 / n] * n
        p_g = [eps * e + (1.0 - eps) * g for e, g in zip(explore, exploit, strict=True)]
        return Decision(behaviors, weight, tuple(p_ab), tuple(p_g))

    def _grounded(
        self,
        pi: Sequence[float],
        alphas: Sequence[Atom],
        alpha_of: Sequence[Atom],
        qg: Sequence[float],
    ) -> list[float]:
        """π_ab(σ, ·) over ``alphas`` as probabilities of the ground behaviors whose
        abstract behaviors are ``alpha_of``: each α's mass shared among its groundings
        (``grounding``)."""
        p_ab = [0.0] * len(alpha_of)
        for alpha, p in zip(alphas, pi, strict=True):
            members = [i for i, a in enumerate(alpha_of) if a == alpha]
            if self.config.grounding == "uniform":
                shares = [1.0 / len(members)] * len(members)
            else:
                shares = _argmax_share([qg[i] for i in members])
            for i, share in zip(members, shares, strict=True):
                p_ab[i] += p * share
        return p_ab

    def _draw(self, probs: Sequence[float]) -> int:
        u = self.rng.random()
        acc = 0.0
        last = 0
        for i, p in enumerate(probs):
            if p > 0.0:
                acc += p
                last = i
                if u < acc:
                    return i
        return last  # rounding left u just above the total

    def _choose(self, s: Situation, valid: Sequence[Atom], greedy: bool) -> tuple[Atom, bool]:
        """A behavior drawn from ``_policy`` and whether π_ab chose it."""
        d = self._policy(s, valid, greedy)
        w = d.abstract_weight
        from_abstract = w == 1.0 or (w > 0.0 and self.rng.random() < w)
        i = self._draw(d.abstract if from_abstract else d.ground)
        return d.behaviors[i], from_abstract

    def act(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool = False
    ) -> Atom:
        """Choose a behavior without learning; ``last_level`` says which level chose.

        Raises:
            ValueError: no valid behavior.
        """
        behavior, from_abstract = self._choose(situation, valid_behaviors, greedy)
        self.last_level = "abstract" if from_abstract else "ground"
        return behavior

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool = False
    ) -> dict[Atom, float]:
        """The distribution ``act`` draws from, over the valid behaviors."""
        return self._policy(situation, valid_behaviors, greedy).probabilities()

    # --- 3. learning ------------------------------------------------------------

    def begin(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Atom:
        """Start a learning episode in ``situation``; returns the first behavior."""
        cfg = self.config
        self.epsilon = max(cfg.epsilon_min, cfg.epsilon * cfg.epsilon_decay**self.episodes_done)
        self._trace = []
        return self._commit(situation, valid_behaviors)

    def _commit(self, s: Situation, valid: Sequence[Atom]) -> Atom:
        self._meet(s, valid)
        a, from_abstract = self._choose(s, valid, False)
        self.n_ground[s] = self.n_ground.get(s, 0) + 1
        self._current = (s, a)
        self._trace.append((a, from_abstract))
        self.last_level = "abstract" if from_abstract else "ground"
        return a

    def observe(
        self,
        reward: float,
        situation: Situation | None,
        valid_behaviors: Sequence[Atom] | None,
        terminated: bool,
        truncated: bool = False,
    ) -> Atom | None:
        """Learn from the last behavior's outcome; returns the next behavior, or
        ``None`` when the episode ended (``situation`` may be ``None`` then).

        Raises:
            RuntimeError: no episode is running (call :meth:`begin`).
        """
        if self._current is None:
            raise RuntimeError("observe() before begin(): no episode is running")
        s, a = self._current
        if terminated:
            self._update(s, a, reward, None)
            self._end()
            return None
        assert situation is not None and valid_behaviors is not None
        if truncated:
            self._meet(situation, valid_behaviors)
            nxt, _ = self._choose(situation, valid_behaviors, False)
            self._update(s, a, reward, (situation, nxt))
            self._end()
            return None
        nxt = self._commit(situation, valid_behaviors)
        self._update(s, a, reward, (situation, nxt))
        return nxt

    def _end(self) -> None:
        self._current = None
        self.episodes_done += 1

    def _update(self, s: Situation, a: Atom, r: float, following: Key | None) -> None:
        """SARSA on both levels; ``following`` is (s', a'), None at termination."""
        cfg = self.config
        target = r
        if following is not None:
            target += cfg.gamma * self._q_g(*following)
        q = self._q_g(s, a)
        self.q_ground[(s, a)] = q + cfg.alpha * (target - q)
        if not cfg.use_abstract:
            return
        sigma, alpha = self.phi.abstract(s), self.phi.abstract_behavior(a, s)
        target = r
        if following is not None:
            s2, a2 = following
            alpha2 = self.phi.abstract_behavior(a2, s2)
            target += cfg.gamma * self._q_ab(self.phi.abstract(s2), alpha2)
        q = self._q_ab(sigma, alpha)
        self.q_abstract[(sigma, alpha)] = q + cfg.alpha_abstract * (target - q)
        self.n_abstract[sigma] = self.n_abstract.get(sigma, 0) + 1

    # --- 4. episodes --------------------------------------------------------------

    def learn(
        self,
        env: Any,
        episodes: int,
        callback: Callable[[EpisodeRecord], bool | None] | None = None,
        progress: bool = True,
        reset_seeds: Sequence[int] | None = None,
    ) -> list[EpisodeRecord]:
        """Learn for ``episodes`` episodes on ``env``.

        ``env`` is any Gymnasium env whose observations are :class:`Situation` values
        and whose ``info["valid_behaviors"]`` lists the valid ground behaviors.
        Episode i of this agent's life resets with ``seed + i`` (``config.seed``)
        unless ``reset_seeds`` gives one seed per episode.

        Args:
            env: the environment.
            episodes: how many episodes.
            callback: called with each record; returning ``False`` stops learning.
            progress: show a tqdm bar (if tqdm is installed).
            reset_seeds: explicit reset seeds, one per episode.

        Returns:
            One :class:`EpisodeRecord` per episode run.
        """
        seeds = self._seeds(episodes, reset_seeds, self.episodes_done)
        # The export averages Q_ab over the last ⌈f·n⌉ episodes of this call.
        self._q_sums, self._q_counts = {}, {}
        averaged = math.ceil(self.config.export_average * len(seeds))
        self._average_from = len(seeds) - averaged
        return self._run(env, seeds, True, False, callback, progress, "learn")

    def evaluate(
        self,
        env: Any,
        episodes: int,
        greedy: bool = True,
        reset_seeds: Sequence[int] | None = None,
        progress: bool = False,
    ) -> list[EpisodeRecord]:
        """Run ``episodes`` episodes without learning (greedy by default).

        Episode i resets with ``config.seed + i`` unless ``reset_seeds`` is given;
        records are numbered from 0. With ``greedy=False`` actions are sampled as in
        learning, with the current ε.
        """
        seeds = self._seeds(episodes, reset_seeds, 0)
        return self._run(env, seeds, False, greedy, None, progress, "evaluate")

    def _seeds(self, episodes: int, given: Sequence[int] | None, start: int) -> list[int]:
        if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 0:
            raise ValueError(f"episodes must be a non-negative integer, got {episodes!r}")
        if given is None:
            return [self.config.seed + start + i for i in range(episodes)]
        seeds = [int(s) for s in given]
        if len(seeds) < episodes:
            raise ValueError(f"reset_seeds has {len(seeds)} seeds for {episodes} episodes")
        return seeds[:episodes]

    def _run(
        self,
        env: Any,
        seeds: list[int],
        learning: bool,
        greedy: bool,
        callback: Callable[[EpisodeRecord], bool | None] | None,
        progress: bool,
        desc: str,
    ) -> list[EpisodeRecord]:
        bar = _progress_bar(len(seeds), desc) if progress else None
        records: list[EpisodeRecord] = []
        try:
            for k, seed in enumerate(seeds):
                number = self.episodes_done if learning else k
                record = self._episode(env, seed, number, learning, greedy)
                records.append(record)
                if learning and k >= self._average_from:
                    self._add_to_average()
                if bar is not None:
                    wins = sum(r.success for r in records[-20:])
                    bar.set_postfix(success=f"{wins / min(len(records), 20):.2f}", refresh=False)
                    bar.update(1)
                if callback is not None and callback(record) is False:
                    break
        finally:
            if bar is not None:
                bar.close()
        return records

    def _episode(
        self, env: Any, seed: int, number: int, learning: bool, greedy: bool
    ) -> EpisodeRecord:
        obs, info = env.reset(seed=seed)
        self._trace = []
        guard = self.config.stall_guard and not learning
        before: list[Any] = [None]  # the situation the last behavior was chosen in

        def next_action(obs: Any, info: Mapping[str, Any]) -> Atom:
            valid = _valid(env, obs, info)
            if learning and not self._trace:
                return self.begin(obs, valid)
            if guard and self._trace:
                valid = unstalled(valid, obs, before[0], self._trace[-1][0])
            before[0] = obs
            action, from_abstract = self._choose(obs, valid, greedy)
            self._trace.append((action, from_abstract))
            return action

        action: Atom | None = next_action(obs, info)
        total = 0.0
        ticks = 0
        path = 0.0
        steps = 0
        terminated = truncated = False
        while action is not None:
            obs, reward, terminated, truncated, info = env.step(action)
            steps += 1
            total += float(reward)
            ticks += int(info.get("ticks", 0))
            path += float(info.get("path_length", 0.0))
            if learning:
                valid = None if terminated else _valid(env, obs, info)
                action = self.observe(float(reward), obs, valid, terminated, truncated)
            elif terminated or truncated:
                action = None
            else:
                action = next_action(obs, info)
        levels = "".join("a" if lv else "g" for _, lv in self._trace[:steps])
        n_abstract = levels.count("a")
        return EpisodeRecord(
            episode=number,
            episode_return=total,
            success=bool(info.get("success", terminated)),
            behaviors=steps,
            ticks=ticks,
            path_length=path,
            n_abstract=n_abstract,
            n_ground=len(levels) - n_abstract,
            seed=seed,
            truncated=bool(truncated and not terminated),
            levels=levels,
            actions=tuple(a for a, _ in self._trace[:steps]),
        )

    def _add_to_average(self) -> None:
        sums, counts = self._q_sums, self._q_counts
        for key, value in self.q_abstract.items():
            sums[key] = sums.get(key, 0.0) + value
            counts[key] = counts.get(key, 0) + 1

    # --- inspection and export ------------------------------------------------------

    def exported_q_abstract(self) -> dict[Key, float]:
        """Q_ab as exported: each pair's mean over the averaged episodes of the last
        ``learn`` call (``SarsaConfig.export_average``), its current value where it
        was not averaged."""
        sums, counts = self._q_sums, self._q_counts
        return {
            key: sums[key] / counts[key] if key in counts else value
            for key, value in self.q_abstract.items()
        }

    def q_value(self, situation: Situation, behavior: Atom) -> float:
        """Q_g(s, a); for a situation not met while learning, the initial value it
        would get now."""
        return self._q_g(situation, behavior)

    def q_abstract_value(self, situation: Situation, behavior: Atom) -> float:
        """Q_ab(φ(s), α) for a ground situation and one of its behaviors."""
        phi = self.phi
        return self._q_ab(phi.abstract(situation), phi.abstract_behavior(behavior, situation))

    def visits(self, situation: Situation) -> int:
        """n(s): how often the learner acted in ``situation`` while learning."""
        return self.n_ground.get(situation, 0)

    def q_abstract_table(self, exported: bool = False) -> dict[Situation, dict[Atom, float]]:
        """Q_ab as ``{σ: {α: value}}`` over the updated or loaded pairs, sorted by str
        (``exported``: the values :meth:`save` writes, :meth:`exported_q_abstract`)."""
        table = self.exported_q_abstract() if exported else self.q_abstract
        out: dict[Situation, dict[Atom, float]] = {}
        for (sigma, alpha), value in sorted(table.items(), key=lambda kv: str(kv[0][1])):
            out.setdefault(sigma, {})[alpha] = value
        return dict(sorted(out.items(), key=lambda kv: str(kv[0])))

    def abstract_policy(self) -> AbstractPolicy:
        """π_ab as a table over every abstract situation met, each row over the
        abstract behaviors found valid there (a starting π_0 blended in as when
        acting; its row is averaged over the ground situations of σ met).

        The metadata's ``"visits"`` gives, per σ, the actions chosen in its ground
        situations while learning (so readers can sort by experience).
        """
        if not self.config.use_abstract:
            raise ConfigError("SarsaConfig.use_abstract = False: there is no abstract policy")
        priors: dict[Situation, list[dict[Atom, float]]] = {}
        for (s, _), row in self._prior_rows.items():
            if row is not None:
                priors.setdefault(self.phi.abstract(s), []).append(row)
        table: dict[Situation, dict[Atom, float]] = {}
        exported = self.exported_q_abstract()
        for sigma, found in self._met.items():
            alphas = sorted(found, key=str)
            rows = priors.get(sigma)
            prior = None
            if rows:
                prior = {
                    alpha: sum(r.get(alpha, 0.0) for r in rows) / len(rows) for alpha in alphas
                }
            probs = self._pi_ab(sigma, alphas, prior, self.config.export_temperature, exported)
            table[sigma] = dict(zip(alphas, probs, strict=True))
        visits = {str(sigma): 0 for sigma in self._met}
        for s, n in self.n_ground.items():
            visits[str(self.phi.abstract(s))] += n
        metadata = {
            "source": "TwoLevelSarsa",
            "episodes": self.episodes_done,
            "config": self.config.to_dict(),
            "abstraction": self.phi.name,
            "visits": dict(sorted(visits.items())),
        }
        return AbstractPolicy(table, metadata=metadata)

    def save(
        self, policy_path: str | os.PathLike[str], q_abstract_path: str | os.PathLike[str]
    ) -> str:
        """Save π_ab and Q_ab (the files :meth:`from_transfer` reads) as one unit.

        Both files get the same fresh ``run_id`` in their metadata, and
        :meth:`from_transfer` refuses two files whose ids differ, so a save that
        stopped between the two files cannot pass for a whole one. Each file is
        written atomically (no temporary file is left, the umask is respected).

        Returns:
            The run id.
        """
        run_id = uuid.uuid4().hex
        meta = {
            RUN_ID: run_id,
            "episodes": self.episodes_done,
            "config": self.config.to_dict(),
            "abstraction": self.phi.name,
        }
        policy = self.abstract_policy()
        policy.metadata[RUN_ID] = run_id
        # Q_ab first: a policy file is never newer than the table it was saved with.
        save_q_abstract(self.q_abstract_table(exported=True), q_abstract_path, metadata=meta)
        policy.save(policy_path)
        return run_id

    @property
    def sizes(self) -> dict[str, int]:
        """Entries of each table."""
        return {
            "q_ground": len(self.q_ground),
            "q_abstract": len(self.q_abstract),
            "situations": len(self.n_ground),
        }

    def __repr__(self) -> str:
        return (
            f"TwoLevelSarsa(episodes_done={self.episodes_done}, "
            f"q_ground={len(self.q_ground)}, q_abstract={len(self.q_abstract)})"
        )


def _valid(env: Any, obs: Any, info: Mapping[str, Any]) -> Sequence[Atom]:
    if not isinstance(obs, Situation):
        raise TypeError(f"{env}: observations must be Situations, got {type(obs).__name__}")
    valid = info.get("valid_behaviors")
    if valid is None:
        raise ValueError(f'{env}: info has no "valid_behaviors"')
    return valid


def _progress_bar(total: int, desc: str) -> Any:
    try:
        from tqdm.auto import tqdm
    except ImportError:  # tqdm is an optional extra
        return None
    return tqdm(total=total, desc=desc, unit="episode", leave=False)
