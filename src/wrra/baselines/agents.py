"""Agents that act without learning: the oracle that knows the map, and fixed policies.

All run episodes through :func:`run_episodes`, which returns the same
:class:`~wrra.relational.records.EpisodeRecord` values as the learners, so the
benchmark treats every method alike.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from wrra.envs.house_env import HouseEnv
from wrra.envs.layout import Start
from wrra.envs.oracle import oracle_route
from wrra.errors import LayoutError
from wrra.navigation.vocabulary import EXPLORATION, FIND_DOOR
from wrra.relational.logic import Atom, Situation
from wrra.relational.records import EpisodeRecord
from wrra.relational.stall import unstalled

__all__ = [
    "OracleAgent",
    "PolicyAgent",
    "evaluate_agent",
    "oracle_path_length",
    "run_episodes",
    "spl",
]

Chooser = Callable[[Any, Situation, tuple[Atom, ...]], Atom]


def spl(success: bool, path_length: float, oracle_length: float) -> float:
    """Success weighted by path length, S·ℓ/max(p, ℓ) (Anderson et al. 2018).

    Args:
        success: whether the episode reached the target (ground truth).
        path_length: p, the length in metres the robot travelled.
        oracle_length: ℓ, the shortest path length in metres (the oracle's).

    Returns:
        0 for a failure. For a success, ℓ/max(p, ℓ), which is 1 when the robot was
        no longer than the oracle. Edge cases: with ℓ = 0 and p = 0 (started in a
        target room and did not move) the value is 1; with ℓ = 0 and p > 0 it is 0,
        as the formula gives (every metre travelled was unnecessary).

    Raises:
        ValueError: a length is negative or not finite.

    >>> spl(True, 12.0, 9.0)
    0.75
    >>> spl(True, 0.0, 0.0), spl(True, 3.0, 0.0), spl(False, 5.0, 5.0)
    (1.0, 0.0, 0.0)
    """
    for name, value in (("path_length", path_length), ("oracle_length", oracle_length)):
        if not math.isfinite(value) or value < 0:
            raise ValueError(f"spl: {name} must be a finite length >= 0, got {value!r}")
    if not success:
        return 0.0
    longest = max(path_length, oracle_length)
    if longest == 0.0:
        return 1.0
    return float(oracle_length / longest)


class OracleAgent:
    """Knows the layout and where the robot truly is; takes the shortest door route.

    It still acts through the env's behaviors and perception (it must look around in
    a new room before the door atoms let it pass, and must see the target room's
    objects to end the episode), so its behaviors and path are the best any agent of
    this env can do, up to the behaviors' own motions. The route's length is the ℓ of
    SPL. When the same behavior toward a door fails twice in an episode, it takes the
    next-best route, without that door. A room of the target class is recognised by
    the objects seen in it: the oracle heads for the nearest one that holds objects,
    and gives up a room that two explorations did not recognise. When every room of
    the target class is given up, it crosses the room it is in toward another of its
    doors (so that perception sees the room from elsewhere) and explores it again.
    """

    #: Explorations of a room of the target class before the oracle tries another.
    EXPLORATIONS_PER_ROOM = 2

    def __init__(self) -> None:
        self._last: Atom | None = None
        self._last_door: str | None = None
        self._failures: dict[tuple[str | None, Atom], int] = {}
        self._avoid: set[str] = set()
        self._explored: dict[str, int] = {}
        self._entered: dict[str, str] = {}
        self._world: Any = None

    def __call__(self, env: Any, situation: Situation, valid: tuple[Atom, ...]) -> Atom:
        base = env.unwrapped
        result = base.last_result
        here = base.world.current_room()
        if base.world is not self._world:  # a new episode (reset builds a new world)
            self._world = base.world
            self._last, self._last_door = None, None  # a new episode
            self._failures, self._avoid, self._explored, self._entered = {}, set(), {}, {}
        if self._last is not None and self._last.predicate == "goToNextPlace" and here:
            self._entered[here] = self._last_door or ""
        if result is not None and result.failure is not None and self._last is not None:
            key = (here, self._last)
            self._failures[key] = self._failures.get(key, 0) + 1
            if self._failures[key] >= 2 and self._last_door is not None:
                self._avoid.add(self._last_door)
        if situation.holds("inUnknownRoom") and not base.perception.is_explored():
            self._last, self._last_door = EXPLORATION, None
            return EXPLORATION
        pose = base.world.pose
        layout = replace(base.layout, start=Start(here, (pose.x, pose.y, pose.theta)))
        layout = self._recognisable(layout)
        try:
            route = oracle_route(layout, avoid=frozenset(self._avoid))
        except LayoutError:  # no route without the failed doors: try them again
            self._avoid = set()
            route = oracle_route(layout)
        self._last, self._last_door = self._choose(base, route, valid)
        if self._last == EXPLORATION and here is not None:
            if self._explored.get(here, 0) >= self.EXPLORATIONS_PER_ROOM:
                # Every target room is given up and this is one: exploring it from
                # where it was explored twice would see the same again.
                self._last, self._last_door = self._cross(base, here, valid)
                if self._last != FIND_DOOR:
                    self._explored[here] = 0
            else:
                self._explored[here] = self._explored.get(here, 0) + 1
        return self._last

    def _cross(self, base: Any, here: str, valid: tuple[Atom, ...]) -> tuple[Atom, str | None]:
        """``goToDoor`` toward a door of room ``here``, the one it was entered by last
        (or ``findDoor()`` when no door of it is in view)."""
        entered = self._entered.get(here)
        doors = sorted(
            (d.id for d in base.layout.doors if here in d.rooms), key=lambda d: d == entered
        )
        for door in doors:
            go = Atom("goToDoor", (door,))
            if go in valid:
                return go, door
        return FIND_DOOR, None

    def _recognisable(self, layout: Any) -> Any:
        """``layout`` with the target class taken from the rooms that cannot end the
        episode (no object in them, or explored enough without being recognised),
        unless that leaves none."""
        furnished = {o.room for o in layout.objects}
        targets = [r for r in layout.rooms if r.room_class == layout.target]
        hopeless = {
            r.id
            for r in targets
            if r.id not in furnished or self._explored.get(r.id, 0) >= self.EXPLORATIONS_PER_ROOM
        }
        if not hopeless or len(hopeless) == len(targets):
            return layout
        rooms = tuple(replace(r, room_class="") if r.id in hopeless else r for r in layout.rooms)
        return replace(layout, rooms=rooms)

    @staticmethod
    def _choose(base: Any, route: Any, valid: tuple[Atom, ...]) -> tuple[Atom, str | None]:
        """The behavior toward the route's first door, and that door."""
        if not route.doors:
            return EXPLORATION, None  # in a room of the target type: recognise it
        door = route.doors[0]
        for b in valid:
            if b.predicate == "goToNextPlace" and base.perception.door_to(b.args[0]) == door:
                return b, door
        go = Atom("goToDoor", (door,))
        return (go, door) if go in valid else (FIND_DOOR, None)


class PolicyAgent:
    """Acts by sampling a policy with ``sample(situation, valid, rng)`` (the paper's
    hand-written policy, a random policy or a loaded abstract policy)."""

    def __init__(self, policy: Any, seed: int = 0) -> None:
        self.policy = policy
        self.rng = np.random.default_rng(seed)

    def __call__(self, env: Any, situation: Situation, valid: tuple[Atom, ...]) -> Atom:
        return self.policy.sample(situation, valid, self.rng)


def run_episodes(
    env: Any,
    agent: Chooser,
    episodes: int,
    reset_seeds: Sequence[int] | None = None,
    seed: int = 0,
    stall_guard: bool = False,
) -> list[EpisodeRecord]:
    """Run ``agent(env, situation, valid_behaviors) -> behavior`` for ``episodes``
    episodes; episode i resets with ``reset_seeds[i]`` (default ``seed + i``).

    With ``stall_guard`` a behavior after which the situation is unchanged is left out
    of the next choice (when another is valid), as ``SarsaConfig.stall_guard`` does
    for the learner."""
    records = []
    for i in range(episodes):
        reset_seed = reset_seeds[i] if reset_seeds is not None else seed + i
        situation, info = env.reset(seed=reset_seed)
        total = 0.0
        ticks = 0
        path = 0.0
        actions: list[Atom] = []
        terminated = truncated = False
        before = None
        while not (terminated or truncated):
            valid = tuple(info["valid_behaviors"])
            if stall_guard and actions:
                valid = tuple(unstalled(valid, situation, before, actions[-1]))
            before = situation
            behavior = agent(env, situation, valid)
            actions.append(behavior)
            situation, reward, terminated, truncated, info = env.step(behavior)
            total += float(reward)
            ticks += int(info.get("ticks", 0))
            path += float(info.get("path_length", 0.0))
        records.append(
            EpisodeRecord(
                episode=i,
                episode_return=total,
                success=bool(info.get("success", terminated)),
                behaviors=len(actions),
                ticks=ticks,
                path_length=path,
                n_abstract=0,
                n_ground=0,
                seed=reset_seed,
                truncated=bool(truncated and not terminated),
                actions=tuple(actions),
            )
        )
    return records


def evaluate_agent(env: Any, agent: Chooser, episodes: int, seed: int = 0) -> list[dict[str, Any]]:
    """Run ``agent`` for ``episodes`` episodes (reset seeds ``seed + i``) and return one
    dict per episode: layout, success, behaviors, path length, the oracle's path length
    (:func:`oracle_path_length`) and SPL."""
    rows = []
    for i in range(episodes):
        # One at a time: with a house family every reset may bring another layout.
        (record,) = run_episodes(env, agent, 1, reset_seeds=[seed + i])
        base = env.unwrapped
        oracle_length = oracle_path_length(base.layout, base.max_behaviors)
        rows.append(
            {
                "layout": base.layout.name,
                "success": record.success,
                "behaviors": record.behaviors,
                "path_length": record.path_length,
                "oracle_length": oracle_length,
                "spl": spl(record.success, record.path_length, oracle_length),
            }
        )
    return rows


@functools.lru_cache(maxsize=256)
def oracle_path_length(layout: Any, max_behaviors: int = 60) -> float:
    """ℓ of SPL for ``layout``: the metres the oracle drives to the target room with
    this env's behaviors (noise-free world, so one episode decides it).

    This is the oracle's own path, not the straight-line route
    (:func:`wrra.envs.oracle.oracle_route`), which no behavior sequence can drive: a new
    room must be looked around before its doors can be used, and the target room before
    it is recognised. The oracle's SPL is therefore 1.
    """
    env = HouseEnv(layout=layout, max_behaviors=max_behaviors)
    (record,) = run_episodes(env, OracleAgent(), 1)
    if not record.success:
        raise RuntimeError(f"the oracle did not reach the target room of {layout.name!r}")
    return record.path_length
