"""Two-level SARSA: a ground and an abstract policy learned from the same experience.

The paper's part (§2.2, after Koga et al.): a ground table Q_g(s, a) over ground
situations and behaviors and an abstract table Q_ab(σ, α) over their abstractions
are both updated on-policy, SARSA on ⟨s_t, a_t, r_t, s_t+1, a_t+1⟩ and on
⟨σ_t, α_t, r_t, σ_t+1, α_t+1⟩ with σ = φ(s) and α the abstract behavior of a in s.
A stochastic abstract policy π_ab(σ, α) = P(α | σ) is derived from Q_ab; acting from
it samples α and grounds it, a = grounding(α, s). A transferred π_ab starts the
learner in a new house with an empty ground table.

Our choices, where the papers leave details open (all in :class:`SarsaConfig`):

- π_ab is a softmax or an ε-soft distribution over the abstract behaviors valid in
  s (those with a valid grounding); invalid ones get no mass.
- Level mixing: in s visited n(s) times while learning, π_ab acts with probability
  kappa / (kappa + n(s)), else Q_g acts ε-greedily. The executed action updates
  both tables whichever level chose it.
- A starting abstract policy π_0 (transferred, or the paper's rules) is blended
  with the learned one: π_ab = β·π_0 + (1 − β)·π_Q, β = transfer_kappa /
  (transfer_kappa + m(σ)), m(σ) counting abstract updates at σ in this learner.
- Grounding is uniform among the valid groundings or by the best Q_g.
- Greedy acting (``act(..., greedy=True)``, ``evaluate``) uses π_ab's most likely
  α when kappa / (kappa + n(s)) >= 1/2, else argmax Q_g; ties share the mass.
- Truncation bootstraps from the action the policy would take next (a time limit
  is not a terminal state); termination does not bootstrap.
- ε decays per episode; every draw uses the learner's seeded generator over
  behaviors sorted by str.

The module reads top to bottom: the tables are plain dicts keyed by (situation,
behavior); :meth:`TwoLevelSarsa.decide` is the one policy function, which acting
(:meth:`~TwoLevelSarsa.act`, learning) samples from and
:meth:`~TwoLevelSarsa.probabilities` reports; then the SARSA update, the episode
loop and the export of π_ab and Q_ab.
"""

from __future__ import annotations

import math
import os
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from wrra.errors import ConfigError, PolicyFormatError
from wrra.relational.abstractions import Abstraction, get_abstraction
from wrra.relational.config import SarsaConfig
from wrra.relational.logic import Atom, Situation, on_order_change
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
from wrra.relational.vocabulary import Vocabulary

__all__ = ["Decision", "TwoLevelSarsa"]

Key = tuple[Situation, Atom]
Distribution = dict[Atom, float]


# ---------------------------------------------------------------------------
# what a situation offers, computed once per (situation, valid behaviors)


@dataclass(frozen=True, slots=True)
class _Options:
    """The valid behaviors of s (sorted by str), σ = φ(s) and the valid abstract
    behaviors, each with its valid groundings."""

    sigma: Situation
    behaviors: tuple[Atom, ...]
    groups: dict[Atom, tuple[Atom, ...]]  # α -> its valid groundings, α sorted by str
    abstract_of: dict[Atom, Atom]  # a -> α


@lru_cache(maxsize=65536)
def _options(situation: Situation, valid: tuple[Atom, ...], phi: Abstraction) -> _Options:
    if not isinstance(situation, Situation):
        raise TypeError(f"expected a Situation, got {type(situation).__name__}")
    for b in valid:
        if not isinstance(b, Atom):
            raise TypeError(f"valid behaviors are Atoms, got {b!r} in {situation}")
    if not valid:
        raise ValueError(f"no valid behavior in {situation}")
    behaviors = tuple(sorted(set(valid), key=str))
    groups: dict[Atom, list[Atom]] = {}
    for b in behaviors:
        groups.setdefault(phi.abstract_behavior(b, situation), []).append(b)
    ordered = {a: tuple(groups[a]) for a in sorted(groups, key=str)}
    abstract_of = {b: alpha for alpha, members in ordered.items() for b in members}
    return _Options(phi.abstract(situation), behaviors, ordered, abstract_of)


# σ depends on the declared predicate order; a newly declared order voids the cache.
on_order_change(_options.cache_clear)


def _ratio(kappa: float, n: int) -> float:
    """kappa / (kappa + n), with 0 for kappa = 0 and 1 for kappa = inf."""
    if kappa == 0.0:
        return 0.0
    if kappa == math.inf:
        return 1.0
    return kappa / (kappa + n)


def _uniform_over_best(values: Mapping[Atom, float]) -> Distribution:
    best = max(values.values())
    share = 1.0 / sum(v == best for v in values.values())
    return {a: (share if v == best else 0.0) for a, v in values.items()}


# ---------------------------------------------------------------------------
# the policy at one situation


@dataclass(frozen=True, slots=True)
class Decision:
    """How the learner acts in one situation: with probability ``abstract_weight``
    π_ab chooses (``from_abstract``, over ground behaviors: α's probability split
    over its groundings), else Q_g does (``from_ground``).

    Both distributions are over the valid behaviors, sorted by str.
    """

    abstract_weight: float
    from_abstract: Distribution
    from_ground: Distribution

    def probabilities(self) -> Distribution:
        """The mixture: P(a | s)."""
        w = self.abstract_weight
        return {
            a: w * self.from_abstract.get(a, 0.0) + (1.0 - w) * p
            for a, p in self.from_ground.items()
        }


def _draw(distribution: Distribution, u: float) -> Atom:
    """The behavior at ``u`` in [0, 1) of the cumulative distribution (str order)."""
    total = 0.0
    last = None
    for behavior, p in distribution.items():
        if p <= 0.0:
            continue
        total += p
        last = behavior
        if u < total:
            return behavior
    assert last is not None
    return last  # rounding left u just above the total


class TwoLevelSarsa:
    """Tabular SARSA at the ground and the abstract level at once.

    Args:
        config: the settings; defaults when omitted.
        abstract_policy: a starting abstract policy π_0 (an :class:`AbstractPolicy`
            loaded from a source task, or a :class:`RulePolicy` such as the paper's
            rules); blended with the learned π_ab as described in the module
            docstring.
        q_abstract: a starting Q_ab ``{σ: {α: value}}`` (e.g. from
            ``load_q_abstract``).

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
        self.q_ground: dict[Key, float] = {}
        """Q_g(s, a) of the pairs updated so far (others are ``config.q_init``)."""
        self.q_abstract: dict[Key, float] = {}
        """Q_ab(σ, α) of the pairs updated or loaded (others are ``q_abstract_init``)."""
        self.n_visits: dict[Situation, int] = {}
        """n(s): actions chosen in s while learning."""
        self.n_abstract_updates: dict[Situation, int] = {}
        """m(σ): updates of Q_ab at σ in this learner."""
        self.prior = abstract_policy
        self.phi: Abstraction = get_abstraction(config.abstraction)
        """φ of the abstract level (``config.abstraction``)."""
        self._prior_rows: dict[tuple[Situation, tuple[Atom, ...]], Distribution | None] = {}
        self._met: dict[tuple[Situation, tuple[Atom, ...]], None] = {}  # ordered set
        self._rng = np.random.default_rng(config.seed)
        self._epsilon = config.epsilon
        self._current: tuple[Situation, _Options, Atom] | None = None
        self._trace: list[tuple[Atom, bool]] = []
        self.episodes_done = 0
        self.last_level: str | None = None
        if q_abstract:
            self._load_q_abstract(q_abstract)

    # construction ---------------------------------------------------------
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
                self.q_abstract[sigma, alpha] = value

    # the policy -----------------------------------------------------------
    def _prior_row(self, situation: Situation, options: _Options) -> Distribution | None:
        """π_0 over the valid abstract behaviors, or None where π_0 has no opinion.

        π_0's probabilities of the ground behaviors are summed over each abstract
        behavior's groundings, so π_0 may use another φ than this learner.
        """
        key = (situation, options.behaviors)
        if key not in self._prior_rows:
            row = None
            prior = self.prior
            if prior is not None and prior.abstract_probabilities(situation, options.behaviors):
                ground = prior.probabilities(situation, options.behaviors)
                mass = {
                    alpha: sum(float(ground.get(a, 0.0)) for a in group)
                    for alpha, group in options.groups.items()
                }
                total = sum(mass.values())
                row = {a: p / total for a, p in mass.items()} if total > 0 else None
            self._prior_rows[key] = row
        return self._prior_rows[key]

    def _learned_pi(self, sigma: Situation, alphas: Sequence[Atom]) -> Distribution:
        """π_Q(σ, ·) from Q_ab: softmax or ε-soft over ``alphas``."""
        cfg = self.config
        qs = {a: self.q_abstract.get((sigma, a), cfg.q_abstract_init) for a in alphas}
        top = max(qs.values())
        if cfg.policy_form == "softmax":
            e = {a: math.exp((q - top) / cfg.temperature) for a, q in qs.items()}
            total = sum(e.values())
            return {a: x / total for a, x in e.items()}
        n_top = sum(q == top for q in qs.values())
        base = cfg.abstract_epsilon / len(qs)
        return {
            a: base + (1.0 - cfg.abstract_epsilon) / n_top if q == top else base
            for a, q in qs.items()
        }

    def abstract_pi(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Distribution:
        """π_ab(φ(s), ·) over the valid abstract behaviors: π_Q blended with π_0."""
        options = _options(situation, tuple(valid_behaviors), self.phi)
        pi = self._learned_pi(options.sigma, list(options.groups))
        prior = self._prior_row(situation, options)
        if prior is not None:
            m = self.n_abstract_updates.get(options.sigma, 0)
            beta = _ratio(self.config.transfer_kappa, m)
            pi = {a: beta * prior[a] + (1.0 - beta) * p for a, p in pi.items()}
        return pi

    def decide(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool = False
    ) -> Decision:
        """The policy in ``situation``: which level acts how often, and how each acts.

        Acting samples from it, :meth:`probabilities` reports its mixture.

        Raises:
            ValueError: no valid behavior.
            TypeError: ``situation`` is not a Situation or a behavior not an Atom.
        """
        cfg = self.config
        options = _options(situation, tuple(valid_behaviors), self.phi)
        self._met[situation, options.behaviors] = None
        q_g = {a: self.q_ground.get((situation, a), cfg.q_init) for a in options.behaviors}

        # Q_g: greedy, or ε-greedy (ε spread uniformly, the rest on the best).
        from_ground = _uniform_over_best(q_g)
        if not greedy:
            eps = self._epsilon
            n = len(q_g)
            from_ground = {a: eps / n + (1.0 - eps) * p for a, p in from_ground.items()}

        # The level: π_ab with weight kappa / (kappa + n(s)); greedy: whichever weighs more.
        weight = 0.0
        if cfg.use_abstract:
            weight = _ratio(cfg.kappa, self.n_visits.get(situation, 0))
            if greedy:
                weight = 1.0 if weight >= 0.5 and cfg.kappa > 0.0 else 0.0
        if weight == 0.0:
            return Decision(0.0, {}, from_ground)

        # π_ab over abstract behaviors (greedy: its most likely ones), then grounding.
        pi = self.abstract_pi(situation, options.behaviors)
        if greedy:
            pi = _uniform_over_best(pi)
        from_abstract = dict.fromkeys(options.behaviors, 0.0)
        for alpha, p in pi.items():
            group = options.groups[alpha]
            if cfg.grounding == "ground_values":
                share = _uniform_over_best({a: q_g[a] for a in group})
            else:
                share = {a: 1.0 / len(group) for a in group}
            for a, s in share.items():
                from_abstract[a] += p * s
        return Decision(weight, from_abstract, from_ground)

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        """The learner's current action distribution over the valid behaviors
        (the mixture of :meth:`decide`, as :meth:`act` samples it)."""
        return self.decide(situation, valid_behaviors).probabilities()

    def _sample(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool
    ) -> tuple[Atom, bool]:
        """A behavior drawn from :meth:`decide`, and whether π_ab chose it."""
        decision = self.decide(situation, valid_behaviors, greedy)
        w = decision.abstract_weight
        from_abstract = w == 1.0 or (w > 0.0 and self._rng.random() < w)
        chosen = decision.from_abstract if from_abstract else decision.from_ground
        return _draw(chosen, float(self._rng.random())), from_abstract

    # acting ---------------------------------------------------------------
    def act(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool = False
    ) -> Atom:
        """Choose a behavior without learning; ``last_level`` says which level chose.

        Raises:
            ValueError: no valid behavior.
        """
        behavior, from_abstract = self._sample(situation, valid_behaviors, greedy)
        self.last_level = "abstract" if from_abstract else "ground"
        return behavior

    # online learning ------------------------------------------------------
    def begin(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Atom:
        """Start a learning episode in ``situation``; returns the first behavior."""
        cfg = self.config
        self._epsilon = max(cfg.epsilon_min, cfg.epsilon * cfg.epsilon_decay**self.episodes_done)
        self._trace = []
        return self._commit(situation, valid_behaviors)

    def _commit(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Atom:
        """Choose the behavior to execute in ``situation`` and count the visit."""
        behavior, from_abstract = self._sample(situation, valid_behaviors, False)
        self.n_visits[situation] = self.n_visits.get(situation, 0) + 1
        self._current = (situation, _options(situation, tuple(valid_behaviors), self.phi), behavior)
        self._trace.append((behavior, from_abstract))
        self.last_level = "abstract" if from_abstract else "ground"
        return behavior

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
        s, options, a = self._current
        if terminated:
            self._update(s, options, a, reward, None)
            self._end()
            return None
        assert situation is not None and valid_behaviors is not None
        if truncated:
            # A time limit is not a terminal state: bootstrap from the action the
            # policy would take next, without executing it.
            a2, _ = self._sample(situation, valid_behaviors, False)
            following = (situation, _options(situation, tuple(valid_behaviors), self.phi), a2)
            self._update(s, options, a, reward, following)
            self._end()
            return None
        a2 = self._commit(situation, valid_behaviors)
        assert self._current is not None
        self._update(s, options, a, reward, self._current)
        return a2

    def _end(self) -> None:
        self._current = None
        self.episodes_done += 1

    def _update(
        self,
        s: Situation,
        options: _Options,
        a: Atom,
        r: float,
        following: tuple[Situation, _Options, Atom] | None,
    ) -> None:
        """SARSA on both levels; ``following`` is (s', its options, a') or None."""
        cfg = self.config
        q = self.q_ground.get((s, a), cfg.q_init)
        target = r
        if following is not None:
            s2, _, a2 = following
            target += cfg.gamma * self.q_ground.get((s2, a2), cfg.q_init)
        self.q_ground[s, a] = q + cfg.alpha * (target - q)
        if not cfg.use_abstract:
            return
        sigma, alpha = options.sigma, options.abstract_of[a]
        qa = self.q_abstract.get((sigma, alpha), cfg.q_abstract_init)
        target = r
        if following is not None:
            _, options2, a2 = following
            key2 = (options2.sigma, options2.abstract_of[a2])
            target += cfg.gamma * self.q_abstract.get(key2, cfg.q_abstract_init)
        self.q_abstract[sigma, alpha] = qa + cfg.alpha_abstract * (target - qa)
        self.n_abstract_updates[sigma] = self.n_abstract_updates.get(sigma, 0) + 1

    # episodes -------------------------------------------------------------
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
        valid = _valid(env, obs, info)
        if learning:
            action: Atom | None = self.begin(obs, valid)
        else:
            self._trace = []
            action, level = self._sample(obs, valid, greedy)
            self._trace.append((action, level))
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
            done = terminated or truncated
            valid = None if terminated else _valid(env, obs, info)
            if learning:
                action = self.observe(float(reward), obs, valid, terminated, truncated)
            elif done:
                action = None
            else:
                action, level = self._sample(obs, valid, greedy)  # type: ignore[arg-type]
                self._trace.append((action, level))
        levels = "".join("a" if lv else "g" for _, lv in self._trace)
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
            levels=levels[:steps],
            actions=tuple(a for a, _ in self._trace[:steps]),
        )

    # inspection and export ------------------------------------------------
    def q_value(self, situation: Situation, behavior: Atom) -> float:
        """Q_g(s, a) (the initial value when never updated)."""
        return self.q_ground.get((situation, behavior), self.config.q_init)

    def q_abstract_value(self, situation: Situation, behavior: Atom) -> float:
        """Q_ab(φ(s), α) for a ground (or abstract) situation and its behavior."""
        key = (self.phi.abstract(situation), self.phi.abstract_behavior(behavior, situation))
        return self.q_abstract.get(key, self.config.q_abstract_init)

    def visits(self, situation: Situation) -> int:
        """n(s): how often the learner acted in ``situation`` while learning."""
        return self.n_visits.get(situation, 0)

    def q_abstract_table(self) -> dict[Situation, dict[Atom, float]]:
        """Q_ab as ``{σ: {α: value}}`` over the updated or loaded pairs."""
        out: dict[Situation, dict[Atom, float]] = {}
        for (sigma, alpha), value in self.q_abstract.items():
            out.setdefault(sigma, {})[alpha] = value
        return {
            s: dict(sorted(r.items(), key=lambda kv: str(kv[0])))
            for s, r in sorted(out.items(), key=lambda kv: str(kv[0]))
        }

    def abstract_policy(self) -> AbstractPolicy:
        """π_ab as a table over every abstract situation met, each row over the
        abstract behaviors found valid there (a starting π_0 blended in as when
        acting; its row is averaged over the ground situations of σ).

        The metadata's ``"visits"`` gives, per σ, the actions chosen in its ground
        situations while learning (so readers can sort by experience).
        """
        if not self.config.use_abstract:
            raise ConfigError("SarsaConfig.use_abstract = False: there is no abstract policy")
        met: dict[Situation, list[tuple[Situation, _Options]]] = {}
        for situation, valid in self._met:
            options = _options(situation, valid, self.phi)
            met.setdefault(options.sigma, []).append((situation, options))
        table: dict[Situation, dict[Atom, float]] = {}
        visits: dict[str, int] = {}
        for sigma, group in met.items():
            alphas = sorted({a for _, o in group for a in o.groups}, key=str)
            pi = self._learned_pi(sigma, alphas)
            rows = [r for s, o in group if (r := self._prior_row(s, o)) is not None]
            if rows:
                prior = {a: sum(r.get(a, 0.0) for r in rows) / len(rows) for a in alphas}
                beta = _ratio(self.config.transfer_kappa, self.n_abstract_updates.get(sigma, 0))
                pi = {a: beta * prior[a] + (1.0 - beta) * p for a, p in pi.items()}
            table[sigma] = pi
            visits[str(sigma)] = sum(self.n_visits.get(s, 0) for s in {s for s, _ in group})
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
        save_q_abstract(self.q_abstract_table(), q_abstract_path, metadata=meta)
        policy.save(policy_path)
        return run_id

    @property
    def sizes(self) -> dict[str, int]:
        """Entries of each table."""
        return {
            "q_ground": len(self.q_ground),
            "q_abstract": len(self.q_abstract),
            "situations": len(self.n_visits),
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
