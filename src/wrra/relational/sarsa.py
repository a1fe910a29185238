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
  α when kappa / (kappa + n(s)) >= 1/2, else argmax Q_g; ties are broken at random.
- Truncation bootstraps from the action the policy would take next (a time limit
  is not a terminal state); termination does not bootstrap.
- ε decays per episode; ties and samples use the learner's seeded generator over
  behaviors sorted by str.
"""

from __future__ import annotations

import math
import os
import uuid
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from wrra.errors import ConfigError, PolicyFormatError
from wrra.relational.abstraction import abstract, abstract_behavior
from wrra.relational.config import SarsaConfig
from wrra.relational.interning import Choices, Interner, pack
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
from wrra.relational.vocabulary import Vocabulary

__all__ = ["TwoLevelSarsa"]

_BUFFER = 4096


def _ratio(kappa: float, n: int) -> float:
    """kappa / (kappa + n), with 0 for kappa = 0 and 1 for kappa = inf."""
    if kappa == 0.0:
        return 0.0
    if kappa == math.inf:
        return 1.0
    return kappa / (kappa + n)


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
        self.interner = Interner()
        self._qg: dict[int, float] = {}
        self._qab: dict[int, float] = {}
        self._visits: dict[int, int] = {}
        self._ab_updates: dict[int, int] = {}
        self._prior = abstract_policy
        self._prior_rows: dict[int, tuple[float, ...] | None] = {}
        self._rng = np.random.default_rng(config.seed)
        self._buf: list[float] = []
        self._pos = 0
        self._epsilon = config.epsilon
        # Hot-path copies of the (frozen) config: attribute lookups cost per step.
        self._alpha = config.alpha
        self._alpha_abstract = config.alpha_abstract
        self._gamma = config.gamma
        self._q_init = config.q_init
        self._q_abstract_init = config.q_abstract_init
        self._kappa = config.kappa
        self._use_abstract = config.use_abstract
        self._current: tuple[Choices, int] | None = None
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
        return cls(config, abstract_policy=policy, q_abstract=q_ab)

    def _load_q_abstract(self, table: Mapping[Situation, Mapping[Atom, float]]) -> None:
        def fail(problem: str) -> ValueError:
            return ValueError(f"q_abstract: {problem}")

        for sigma, row in _canonical(_items(table), fail, merge=False).items():
            sid = self.interner.abstract_situation_id(sigma)
            for alpha, value in row.items():
                if not math.isfinite(value):
                    raise fail(f"{sigma}: value of {alpha} is {value!r}")
                self._qab[pack(sid, self.interner.abstract_behavior_id(alpha))] = value

    # randomness -----------------------------------------------------------
    def _u(self) -> float:
        pos = self._pos
        if pos == len(self._buf):
            # Batches: one numpy call per 4096 draws instead of one per draw.
            self._buf = self._rng.random(_BUFFER).tolist()
            pos = 0
        self._pos = pos + 1
        return self._buf[pos]

    def _pick(self, values: Sequence[float]) -> int:
        """Index of the maximum, ties broken uniformly."""
        best = max(values)
        ties = [i for i, v in enumerate(values) if v == best]
        return ties[0] if len(ties) == 1 else ties[int(self._u() * len(ties))]

    # policies -------------------------------------------------------------
    def _prior_row(self, c: Choices) -> tuple[float, ...] | None:
        try:
            return self._prior_rows[c.index]
        except KeyError:
            pass
        row = None
        if self._prior is not None:
            situation = self.interner.situation(c.situation_id)
            probs = self._prior.abstract_probabilities(situation, c.behaviors)
            if probs is not None:
                row = tuple(float(probs.get(a, 0.0)) for a in c.abstract_behaviors)
                total = sum(row)
                row = tuple(p / total for p in row) if total > 0 else None
        self._prior_rows[c.index] = row
        return row

    def _learned_pi(self, keys: Sequence[int]) -> list[float]:
        cfg = self.config
        init = cfg.q_abstract_init
        qab = self._qab
        qs = [qab.get(k, init) for k in keys]
        if cfg.policy_form == "softmax":
            top = max(qs)
            t = cfg.temperature
            e = [math.exp((q - top) / t) for q in qs]
            total = sum(e)
            return [x / total for x in e]
        top = max(qs)
        greedy = [q == top for q in qs]
        n_top = sum(greedy)
        eps = cfg.abstract_epsilon
        base = eps / len(qs)
        return [base + (1.0 - eps) / n_top if g else base for g in greedy]

    def _pi(self, c: Choices) -> list[float]:
        """π_ab(σ, ·) over ``c.abstract_behaviors``."""
        probs = self._learned_pi(c.abstract_keys)
        if self._prior is not None:
            row = self._prior_row(c)
            if row is not None:
                beta = _ratio(self.config.transfer_kappa, self._ab_updates.get(c.abstract_id, 0))
                probs = [beta * r + (1.0 - beta) * p for r, p in zip(row, probs, strict=True)]
        return probs

    def _choose_ground(self, c: Choices, greedy: bool) -> int:
        keys = c.keys
        n = len(keys)
        eps = self._epsilon
        if not greedy and eps > 0.0 and self._u() < eps:
            return int(self._u() * n)
        if n == 1:
            return 0
        get = self._qg.get
        init = self._q_init
        # One pass for the maximum; ties (common while Q_g is young) get a second.
        best = get(keys[0], init)
        pos = 0
        tied = False
        for i in range(1, n):
            v = get(keys[i], init)
            if v > best:
                best, pos, tied = v, i, False
            elif v == best:
                tied = True
        if not tied:
            return pos
        ties = [i for i in range(n) if get(keys[i], init) == best]
        return ties[int(self._u() * len(ties))]

    def _choose_abstract(self, c: Choices, greedy: bool) -> int:
        probs = self._pi(c)
        if greedy:
            j = self._pick(probs)
        else:
            u = self._u()
            j = len(probs) - 1
            acc = 0.0
            for i, p in enumerate(probs):
                acc += p
                if u < acc:
                    j = i
                    break
        group = c.groups[j]
        if len(group) == 1:
            return group[0]
        if self.config.grounding == "uniform":
            return group[int(self._u() * len(group))]
        qg = self._qg
        init = self.config.q_init
        return group[self._pick([qg.get(c.keys[i], init) for i in group])]

    def _choose(self, c: Choices, greedy: bool) -> tuple[int, bool]:
        """(position of the chosen behavior in ``c``, whether π_ab chose it)."""
        if not c.behaviors:
            raise ValueError(f"no valid behavior in {self.interner.situation(c.situation_id)}")
        if self._use_abstract:
            kappa = self._kappa
            if kappa > 0.0:
                n = self._visits.get(c.situation_id, 0)
                if greedy:
                    use = n <= kappa  # kappa / (kappa + n) >= 1/2
                else:
                    use = n == 0 or kappa == math.inf or self._u() * (kappa + n) < kappa
                if use:
                    return self._choose_abstract(c, greedy), True
        return self._choose_ground(c, greedy), False

    # acting ---------------------------------------------------------------
    def act(
        self, situation: Situation, valid_behaviors: Sequence[Atom], greedy: bool = False
    ) -> Atom:
        """Choose a behavior without learning; ``last_level`` says which level chose.

        Raises:
            ValueError: no valid behavior.
        """
        c = self.interner.choices(situation, valid_behaviors)
        i, from_abstract = self._choose(c, greedy)
        self.last_level = "abstract" if from_abstract else "ground"
        return c.behaviors[i]

    def probabilities(
        self, situation: Situation, valid_behaviors: Sequence[Atom]
    ) -> dict[Atom, float]:
        """The learner's current action distribution over the valid behaviors
        (the schedule's mixture of π_ab, grounded uniformly, and ε-greedy Q_g)."""
        c = self.interner.choices(situation, valid_behaviors)
        n = len(c.behaviors)
        out = [0.0] * n
        w = 0.0
        if self.config.use_abstract:
            w = _ratio(self.config.kappa, self._visits.get(c.situation_id, 0))
            for p, group in zip(self._pi(c), c.groups, strict=True):
                if self.config.grounding == "uniform":
                    for i in group:
                        out[i] += w * p / len(group)
                else:
                    qs = [self._qg.get(c.keys[i], self.config.q_init) for i in group]
                    best = [i for i, q in zip(group, qs, strict=True) if q == max(qs)]
                    for i in best:
                        out[i] += w * p / len(best)
        qs = [self._qg.get(k, self.config.q_init) for k in c.keys]
        best = [i for i, q in enumerate(qs) if q == max(qs)]
        for i in range(n):
            greedy = (1.0 - self._epsilon) / len(best) if i in best else 0.0
            out[i] += (1.0 - w) * (self._epsilon / n + greedy)
        return dict(zip(c.behaviors, out, strict=True))

    # online learning ------------------------------------------------------
    def begin(self, situation: Situation, valid_behaviors: Sequence[Atom]) -> Atom:
        """Start a learning episode in ``situation``; returns the first behavior."""
        cfg = self.config
        self._epsilon = max(cfg.epsilon_min, cfg.epsilon * cfg.epsilon_decay**self.episodes_done)
        self._trace = []
        c = self.interner.choices(situation, valid_behaviors)
        i = self._commit(c)
        return c.behaviors[i]

    def _commit(self, c: Choices) -> int:
        i, from_abstract = self._choose(c, False)
        sid = c.situation_id
        visits = self._visits
        visits[sid] = visits.get(sid, 0) + 1
        self._current = (c, i)
        self._trace.append((c.behaviors[i], from_abstract))
        self.last_level = "abstract" if from_abstract else "ground"
        return i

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
        current = self._current
        if current is None:
            raise RuntimeError("observe() before begin(): no episode is running")
        c, i = current
        if terminated:
            self._update(c, i, reward, None, 0)
            self._end()
            return None
        assert situation is not None and valid_behaviors is not None
        c2 = self.interner.choices(situation, valid_behaviors)
        if truncated:
            i2, _ = self._choose(c2, False)
            self._update(c, i, reward, c2, i2)
            self._end()
            return None
        i2 = self._commit(c2)
        self._update(c, i, reward, c2, i2)
        return c2.behaviors[i2]

    def _end(self) -> None:
        self._current = None
        self.episodes_done += 1

    def _update(self, c: Choices, i: int, r: float, c2: Choices | None, i2: int) -> None:
        qg = self._qg
        init = self._q_init
        k = c.keys[i]
        q = qg.get(k, init)
        target = r if c2 is None else r + self._gamma * qg.get(c2.keys[i2], init)
        qg[k] = q + self._alpha * (target - q)
        if not self._use_abstract:
            return
        qab = self._qab
        init = self._q_abstract_init
        ka = c.abstract_keys[c.abstract_of[i]]
        qa = qab.get(ka, init)
        if c2 is None:
            target = r
        else:
            target = r + self._gamma * qab.get(c2.abstract_keys[c2.abstract_of[i2]], init)
        qab[ka] = qa + self._alpha_abstract * (target - qa)
        sigma = c.abstract_id
        updates = self._ab_updates
        updates[sigma] = updates.get(sigma, 0) + 1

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
            c = self.interner.choices(obs, valid)
            i, level = self._choose(c, greedy)
            action = c.behaviors[i]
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
                c = self.interner.choices(obs, valid)  # type: ignore[arg-type]
                i, level = self._choose(c, greedy)
                action = c.behaviors[i]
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
        sid = self.interner.find("situation", situation)
        bid = self.interner.find("behavior", behavior)
        if sid is None or bid is None:
            return self.config.q_init
        return self._qg.get(pack(sid, bid), self.config.q_init)

    def q_abstract_value(self, situation: Situation, behavior: Atom) -> float:
        """Q_ab(φ(s), α) for a ground (or abstract) situation and its behavior."""
        sigma = self.interner.find("abstract_situation", abstract(situation))
        alpha = self.interner.find("abstract_behavior", abstract_behavior(behavior, situation))
        if sigma is None or alpha is None:
            return self.config.q_abstract_init
        return self._qab.get(pack(sigma, alpha), self.config.q_abstract_init)

    def visits(self, situation: Situation) -> int:
        """n(s): how often the learner acted in ``situation`` while learning."""
        sid = self.interner.find("situation", situation)
        return 0 if sid is None else self._visits.get(sid, 0)

    def q_abstract_table(self) -> dict[Situation, dict[Atom, float]]:
        """Q_ab as ``{σ: {α: value}}`` over the updated or loaded pairs."""
        out: dict[Situation, dict[Atom, float]] = {}
        for key, value in self._qab.items():
            sigma, alpha = self.interner.unpack(key)
            row = out.setdefault(self.interner.abstract_situation(sigma), {})
            row[self.interner.abstract_behavior(alpha)] = value
        return {
            s: dict(sorted(r.items(), key=lambda kv: str(kv[0])))
            for s, r in sorted(out.items(), key=lambda kv: str(kv[0]))
        }

    def abstract_policy(self) -> AbstractPolicy:
        """π_ab as a table over every abstract situation met, each row over the
        abstract behaviors found valid there (a starting π_0 blended in as when
        acting; its row is averaged over the ground situations of σ)."""
        if not self.config.use_abstract:
            raise ConfigError("SarsaConfig.use_abstract = False: there is no abstract policy")
        by_sigma: dict[int, list[Choices]] = {}
        for c in self.interner.all_choices():
            if c.abstract_behaviors:
                by_sigma.setdefault(c.abstract_id, []).append(c)
        table: dict[Situation, dict[Atom, float]] = {}
        for sigma, group in by_sigma.items():
            alphas = sorted({a for c in group for a in c.abstract_behaviors}, key=str)
            keys = [pack(sigma, self.interner.abstract_behavior_id(a)) for a in alphas]
            probs = self._learned_pi(keys)
            prior = self._average_prior(group, alphas)
            if prior is not None:
                beta = _ratio(self.config.transfer_kappa, self._ab_updates.get(sigma, 0))
                probs = [beta * r + (1.0 - beta) * p for r, p in zip(prior, probs, strict=True)]
            table[self.interner.abstract_situation(sigma)] = dict(zip(alphas, probs, strict=True))
        metadata = {
            "source": "TwoLevelSarsa",
            "episodes": self.episodes_done,
            "config": self.config.to_dict(),
        }
        return AbstractPolicy(table, metadata=metadata)

    def _average_prior(self, group: list[Choices], alphas: list[Atom]) -> list[float] | None:
        sums = dict.fromkeys(alphas, 0.0)
        n = 0
        for c in group:
            row = self._prior_row(c)
            if row is None:
                continue
            n += 1
            for a, p in zip(c.abstract_behaviors, row, strict=True):
                sums[a] += p
        if n == 0:
            return None
        return [sums[a] / n for a in alphas]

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
        meta = {RUN_ID: run_id, "episodes": self.episodes_done, "config": self.config.to_dict()}
        policy = self.abstract_policy()
        policy.metadata[RUN_ID] = run_id
        # Q_ab first: a policy file is never newer than the table it was saved with.
        save_q_abstract(self.q_abstract_table(), q_abstract_path, metadata=meta)
        policy.save(policy_path)
        return run_id

    @property
    def sizes(self) -> dict[str, int]:
        """Entries of each table and interned values."""
        return {"q_ground": len(self._qg), "q_abstract": len(self._qab), **self.interner.sizes}

    def __repr__(self) -> str:
        return (
            f"TwoLevelSarsa(episodes_done={self.episodes_done}, "
            f"q_ground={len(self._qg)}, q_abstract={len(self._qab)})"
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
