"""Micro-benchmark: the learner's own cost per SARSA step.

Both sides replay the same pre-generated stream of relational observations (the
env costs nothing here), so the figures are the cost of choosing an action and
updating the tables:

- reference: a plain pure-Python SARSA step, ε-greedy on a dict keyed by
  ``(frozenset of atoms, behavior)``;
- ``TwoLevelSarsa`` (plain dict tables), with both levels and with ``use_abstract=False``.

The learner's budget is a share of the env's cost: one ``HouseEnv.step`` runs a whole
behavior (milliseconds of physics and perception), and the learner should stay under
5% of it.

The stream is replayed twice per measurement, once to warm the tables, once timed;
the best of ``repeat`` timings is kept. "Fresh" replays hand over new Situation and
Atom objects every step, as an env that builds its observations from scratch does;
the other replays reuse the same objects, as an env with a cache of situations does.
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence

import numpy as np

from wrra.relational.config import SarsaConfig
from wrra.relational.logic import Atom, Situation
from wrra.relational.sarsa import TwoLevelSarsa

__all__ = ["make_stream", "sarsa_step_cost"]

Step = tuple[Situation, list[Atom], float, bool]

_KINDS = ("k1", "k2", "k3", "k4", "k5")


def _random_situation(rng: np.random.Generator) -> tuple[Situation, list[Atom]]:
    # The shape of a typical task situation: a kind of place, a few flags, up to three
    # objects in view (each fresh or used) and sometimes a next place.
    kind = _KINDS[int(rng.integers(len(_KINDS)))]
    atoms = [Atom("kind", (kind,)), Atom("notGoal", (kind,))]
    objects = [f"o{int(i)}" for i in rng.choice(8, size=int(rng.integers(0, 4)), replace=False)]
    atoms.append(Atom("seeSome") if objects else Atom("seeNone"))
    atoms.append(Atom("someFresh") if rng.random() < 0.7 else Atom("allUsed"))
    valid = [Atom("look"), Atom("search")]
    for o in objects:
        seen = "used" if rng.random() < 0.4 else "fresh"
        atoms.append(Atom(seen, (o,)))
        valid.append(Atom("approach", (o,)))
    if objects and rng.random() < 0.4:
        place = f"q{int(rng.integers(1, 9))}"
        atoms.append(Atom("nextPlace", (place,)))
        valid.append(Atom("enter", (place,)))
    return Situation(frozenset(atoms)), sorted(valid, key=str)


def make_stream(n_steps: int, n_situations: int = 60, seed: int = 0) -> list[Step]:
    """``n_steps`` observations ``(situation, valid behaviors, reward, terminated)``
    drawn from a pool of ``n_situations`` random situations; episodes
    last 5 to 30 steps."""
    rng = np.random.default_rng(seed)
    pool = [_random_situation(rng) for _ in range(n_situations)]
    stream: list[Step] = []
    left = int(rng.integers(5, 31))
    for _ in range(n_steps):
        s, valid = pool[int(rng.integers(n_situations))]
        left -= 1
        done = left == 0
        if done:
            left = int(rng.integers(5, 31))
        stream.append((s, valid, 10.0 if done else -1.0, done))
    return stream


def _fresh(stream: Sequence[Step]) -> list[Step]:
    return [
        (Situation(frozenset(Atom(a.predicate, a.args) for a in s.atoms)),
         [Atom(b.predicate, b.args) for b in valid], r, d)
        for s, valid, r, d in stream
    ]  # fmt: skip


def _reference(stream: Sequence[Step], passes: int) -> float:
    """Seconds for the last of ``passes`` replays of a frozenset-keyed SARSA."""
    q: dict[tuple[frozenset[Atom], Atom], float] = {}
    rnd = random.Random(0).random
    alpha, gamma, eps = 0.5, 0.95, 0.1

    def choose(atoms: frozenset[Atom], valid: list[Atom]) -> Atom:
        if rnd() < eps:
            return valid[int(rnd() * len(valid))]
        best, best_q = valid[0], q.get((atoms, valid[0]), 0.0)
        for a in valid[1:]:
            v = q.get((atoms, a), 0.0)
            if v > best_q:
                best, best_q = a, v
        return best

    elapsed = 0.0
    for _ in range(passes):
        start = time.perf_counter()
        s, valid, _, _ = stream[0]
        atoms = s.atoms
        a = choose(atoms, valid)
        for s2, valid2, r, done in stream[1:]:
            key = (atoms, a)
            old = q.get(key, 0.0)
            atoms2 = s2.atoms
            if done:
                q[key] = old + alpha * (r - old)
            else:
                a2 = choose(atoms2, valid2)
                q[key] = old + alpha * (r + gamma * q.get((atoms2, a2), 0.0) - old)
            atoms, a = atoms2, (choose(atoms2, valid2) if done else a2)
        elapsed = time.perf_counter() - start
    return elapsed


def _learner(stream: Sequence[Step], passes: int, use_abstract: bool) -> float:
    agent = TwoLevelSarsa(SarsaConfig(use_abstract=use_abstract, seed=0))
    elapsed = 0.0
    for _ in range(passes):
        start = time.perf_counter()
        s, valid, _, _ = stream[0]
        agent.begin(s, valid)
        observe = agent.observe
        begin = agent.begin
        for s2, valid2, r, done in stream[1:]:
            if observe(r, s2, valid2, done) is None:
                begin(s2, valid2)
        elapsed = time.perf_counter() - start
    return elapsed


def sarsa_step_cost(n_steps: int = 20_000, repeat: int = 3, seed: int = 0) -> dict[str, float]:
    """Cost per step (act + update) of the learner against the plain reference.

    Returns:
        Microseconds per step (``*_us``) and ratios to the reference measured in the
        same run (``*_ratio``), for reused and fresh observation objects.
    """
    if n_steps < 2:
        raise ValueError(f"n_steps must be at least 2, got {n_steps}")
    stream = make_stream(n_steps, seed=seed)
    fresh = _fresh(stream)
    out: dict[str, float] = {"steps": float(n_steps)}
    for label, data in (("", stream), ("fresh_", fresh)):
        ref = min(_reference(data, 2) for _ in range(repeat))
        two = min(_learner(data, 2, True) for _ in range(repeat))
        ground = min(_learner(data, 2, False) for _ in range(repeat))
        per = 1e6 / (n_steps - 1)
        out[f"{label}reference_us"] = ref * per
        out[f"{label}two_level_us"] = two * per
        out[f"{label}ground_us"] = ground * per
        out[f"{label}two_level_ratio"] = two / ref
        out[f"{label}ground_ratio"] = ground / ref
    return out


def main() -> None:  # pragma: no cover - a console report
    result = sarsa_step_cost()
    print(f"SARSA step cost over {int(result['steps'])} steps (µs per step, ratio to reference)")
    print("| observations | reference | two-level | ratio | ground only | ratio |")
    print("|---|---|---|---|---|---|")
    for label, name in (("", "reused"), ("fresh_", "fresh")):
        print(
            f"| {name} | {result[label + 'reference_us']:.2f} | "
            f"{result[label + 'two_level_us']:.2f} | {result[label + 'two_level_ratio']:.2f} | "
            f"{result[label + 'ground_us']:.2f} | {result[label + 'ground_ratio']:.2f} |"
        )


if __name__ == "__main__":  # pragma: no cover
    main()
