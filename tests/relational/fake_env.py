"""A small table-driven relational env for learner tests (no physics).

Observations are :class:`Situation` values, actions ground behaviors (:class:`Atom`),
and ``info["valid_behaviors"]`` lists the valid behaviors sorted by ``str``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium
from gymnasium import spaces

from wrra.relational import Atom, Situation


class _ValueSpace(spaces.Space):
    def __init__(self, kind: type) -> None:
        self.kind = kind
        super().__init__(shape=None, dtype=None)

    def contains(self, x: Any) -> bool:
        return isinstance(x, self.kind)


class FakeRelationalEnv(gymnasium.Env):
    """A deterministic MDP over named states.

    Args:
        situations: state name -> the situation observed there.
        transitions: state name -> {behavior: (next state, reward)}.
        start: the initial state.
        outcomes: terminal state -> whether reaching it is a success.
        max_steps: behaviors before truncation.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        situations: Mapping[str, Situation],
        transitions: Mapping[str, Mapping[Atom, tuple[str, float]]],
        start: str,
        outcomes: Mapping[str, bool],
        max_steps: int = 10,
    ) -> None:
        self.situations = dict(situations)
        self.transitions = {k: dict(v) for k, v in transitions.items()}
        self.start = start
        self.outcomes = dict(outcomes)
        self.max_steps = max_steps
        self.observation_space = _ValueSpace(Situation)
        self.action_space = _ValueSpace(Atom)
        self.reset_seeds: list[int | None] = []
        self.state = start
        self.steps = 0

    def _info(self) -> dict[str, Any]:
        valid = sorted(self.transitions.get(self.state, {}), key=str)
        return {"valid_behaviors": valid, "state": self.state}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.reset_seeds.append(seed)
        self.state = self.start
        self.steps = 0
        return self.situations[self.state], self._info()

    def step(self, action: Atom):
        moves = self.transitions[self.state]
        if action not in moves:
            raise ValueError(f"{action} is not valid in state {self.state}")
        self.state, reward = moves[action]
        self.steps += 1
        terminated = self.state in self.outcomes
        truncated = not terminated and self.steps >= self.max_steps
        info = self._info()
        info.update(ticks=7, path_length=0.5)
        if terminated:
            info["success"] = self.outcomes[self.state]
        return self.situations[self.state], reward, terminated, truncated, info


def chain_env() -> FakeRelationalEnv:
    """a --findDoor()/-1--> b --findDoor()/+10--> goal; a and b share φ."""
    a = Situation.parse("inRoom(r1) ∧ nonTargetRoom(r1) ∧ seeNoDoors()")
    b = Situation.parse("inRoom(r2) ∧ nonTargetRoom(r2) ∧ seeNoDoors()")
    goal = Situation.parse("inRoom(kitchen) ∧ inTargetRoom()")
    find = Atom("findDoor")
    return FakeRelationalEnv(
        {"a": a, "b": b, "goal": goal},
        {"a": {find: ("b", -1.0)}, "b": {find: ("goal", 10.0)}},
        start="a",
        outcomes={"goal": True},
    )


def house_env(good: str, bad: str, place: str, max_steps: int = 10) -> FakeRelationalEnv:
    """A one-room house: find a door, take the unvisited one (``good``), go through.

    ``bad`` is a visited door leading to a trap (failure, reward -5); the optimal
    behaviors are findDoor(), goToDoor(good), goToNextPlace(place), return 8.
    """
    room = "inRoom(hall) ∧ nonTargetRoom(hall)"
    s0 = Situation.parse(f"{room} ∧ seeNoDoors() ∧ notAllDoorsVisited()")
    s1 = Situation.parse(
        f"{room} ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "
        f"seeNonVisitedDoor({good}) ∧ seeVisitedDoor({bad})"
    )
    s2 = s1.union([Atom("seeNextPlace", (place,))])
    goal = Situation.parse("inRoom(kitchen) ∧ inTargetRoom()")
    trap = Situation.parse("inRoom(bathroom) ∧ inTargetRoom()")
    explore, find = Atom("exploration"), Atom("findDoor")
    to_good, to_bad = Atom("goToDoor", (good,)), Atom("goToDoor", (bad,))
    through = Atom("goToNextPlace", (place,))
    return FakeRelationalEnv(
        {"s0": s0, "s1": s1, "s2": s2, "goal": goal, "trap": trap},
        {
            "s0": {explore: ("s0", -1.0), find: ("s1", -1.0)},
            "s1": {
                explore: ("s0", -1.0),
                find: ("s1", -1.0),
                to_good: ("s2", -1.0),
                to_bad: ("trap", -5.0),
            },
            "s2": {find: ("s1", -1.0), to_bad: ("trap", -5.0), through: ("goal", 10.0)},
        },
        start="s0",
        outcomes={"goal": True, "trap": False},
        max_steps=max_steps,
    )


def stall_env(max_steps: int = 10) -> FakeRelationalEnv:
    """In ``a``, exploration() changes nothing (a stall); findDoor() reaches the goal."""
    a = Situation.parse("inRoom(r1) ∧ nonTargetRoom(r1) ∧ seeNoDoors()")
    goal = Situation.parse("inRoom(kitchen) ∧ inTargetRoom()")
    return FakeRelationalEnv(
        {"a": a, "goal": goal},
        {"a": {Atom("exploration"): ("a", -1.0), Atom("findDoor"): ("goal", 10.0)}},
        start="a",
        outcomes={"goal": True},
        max_steps=max_steps,
    )
