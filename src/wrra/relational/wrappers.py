"""Gymnasium wrappers over relational envs: abstract situations, and flat features.

Both work on any env whose observations are ground :class:`Situation` values and
whose ``info["valid_behaviors"]`` lists the applicable ground behaviors.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.spaces import BehaviorSpace, SituationSpace
from wrra.relational.vocabulary import EXPLORATION, FIND_DOOR, check_behavior

__all__ = ["AbstractSituations", "FlatFeatures"]

#: Argument given to a behavior that could not be grounded: the env then sees a
#: well-formed behavior that is not applicable (a no-op step with its penalty).
UNBOUND = "unbound"


def _inapplicable(behavior: Atom) -> Atom:
    return Atom(behavior.predicate, (UNBOUND,) * behavior.arity)


class AbstractSituations(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Observe abstract situations φ(s); act with abstract behaviors.

    The observation is ``abstract(s)`` (constants replaced by canonically named
    variables); the action an abstract behavior such as ``goToDoor(Y)``, grounded by a
    seeded uniform choice among its valid groundings in the current ground situation
    (``info["grounding"]`` says which). An abstract behavior with no valid grounding is
    passed on as an inapplicable behavior (a no-op step with the env's penalty).
    ``info["valid_abstract_behaviors"]`` lists the abstract behaviors that have one.
    """

    def __init__(self, env: gymnasium.Env) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.Wrapper.__init__(self, env)
        self.observation_space = SituationSpace(abstract=True)
        self.action_space = BehaviorSpace(abstract=True)
        self._ground: Situation = Situation()
        self._valid: tuple[Atom, ...] = ()
        self._rng = np.random.default_rng(0)

    def _annotate(self, info: dict[str, Any]) -> dict[str, Any]:
        from wrra.relational.abstraction import abstract_behavior

        self._valid = tuple(info.get("valid_behaviors", ()))
        info["valid_abstract_behaviors"] = tuple(
            sorted({abstract_behavior(b, self._ground) for b in self._valid}, key=str)
        )
        return info

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        from wrra.relational.abstraction import abstract

        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:
            # A stream of its own, so grounding draws never shift the env's.
            self._rng = np.random.default_rng([seed, 0x5EED])
        self._ground = obs
        return abstract(obs), self._annotate(dict(info))

    def step(self, action: Atom | str):
        from wrra.relational.abstraction import abstract, grounding

        if isinstance(action, str):
            action = Atom.parse(action)
        check_behavior(action)
        if not all(is_variable(a) for a in action.args):
            raise ValueError(f"AbstractSituations takes abstract behaviors, got {action}")
        candidates = [g for g in grounding(action, self._ground) if g in self._valid]
        if candidates:
            ground = candidates[int(self._rng.integers(len(candidates)))]
        else:
            ground = _inapplicable(action)
        obs, reward, terminated, truncated, info = self.env.step(ground)
        self._ground = obs
        info = self._annotate(dict(info))
        info["grounding"] = ground
        return abstract(obs), reward, terminated, truncated, info

    @property
    def ground_situation(self) -> Situation:
        """The ground situation behind the last abstract observation."""
        return self._ground


class FlatFeatures(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """A fixed-length binary observation and ``Discrete`` actions for flat agents.

    Observation (``MultiBinary(n)``, int8), in this order:

    - ``inRoom(r)`` one-hot over the room constants (``rooms``);
    - ``inTargetRoom``, ``nonTargetRoom``, ``inUnknownRoom``, ``seeDoors``,
      ``seeNoDoors``, ``notAllDoorsVisited``, ``allDoorsVisited``, ``seeNextPlace``;
    - the target room class, one-hot over ``rooms``;
    - ``max_doors`` door slots of two bits each (seen, visited). The doors seen now
      fill the slots unvisited first, each group sorted by name, so slot 0 is the
      first unvisited door in view.

    Actions (``Discrete(3 + max_doors)``): 0 ``findDoor()``, 1 ``exploration()``,
    2 ``goToNextPlace(p)`` for the place seen through the door, ``3 + i``
    ``goToDoor`` of the door in slot ``i``. ``action_masks()`` (what sb3-contrib's
    MaskablePPO calls) and ``info["action_mask"]`` mark the applicable ones; a masked
    action is passed on as an inapplicable behavior (a no-op with the env's penalty).
    """

    FLAGS = (
        "inTargetRoom",
        "nonTargetRoom",
        "inUnknownRoom",
        "seeDoors",
        "seeNoDoors",
        "notAllDoorsVisited",
        "allDoorsVisited",
        "seeNextPlace",
    )

    def __init__(
        self, env: gymnasium.Env, max_doors: int = 6, rooms: tuple[str, ...] | None = None
    ) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self, max_doors=max_doors, rooms=rooms)
        gymnasium.Wrapper.__init__(self, env)
        if max_doors < 1:
            raise ValueError(f"FlatFeatures: max_doors must be >= 1, got {max_doors}")
        if rooms is None:
            from wrra.kb import OmicsKB, constant_name

            rooms = tuple(constant_name(r) for r in OmicsKB.load().rooms)
        self.rooms = tuple(rooms)
        self.max_doors = int(max_doors)
        self._room_index = {r: i for i, r in enumerate(self.rooms)}
        n_rooms = len(self.rooms)
        self._flag_offset = n_rooms
        self._target_offset = n_rooms + len(self.FLAGS)
        self._door_offset = self._target_offset + n_rooms
        self.n_features = self._door_offset + 2 * self.max_doors
        self.observation_space = spaces.MultiBinary(self.n_features)
        self.action_space = spaces.Discrete(3 + self.max_doors)
        self._actions: list[Atom | None] = [None] * self.action_space.n
        self._mask = np.zeros(self.action_space.n, dtype=bool)

    def _target_constant(self, info: dict[str, Any]) -> str | None:
        target = info.get("target")
        return None if target is None else target.lower()

    def _encode(self, s: Situation, info: dict[str, Any]) -> np.ndarray:
        x = np.zeros(self.n_features, dtype=np.int8)
        for atom in s.atoms:
            if atom.predicate == "inRoom" and atom.args[0] in self._room_index:
                x[self._room_index[atom.args[0]]] = 1
        for i, flag in enumerate(self.FLAGS):
            if any(a.predicate == flag for a in s.atoms):
                x[self._flag_offset + i] = 1
        target = self._target_constant(info)
        if target in self._room_index:
            x[self._target_offset + self._room_index[target]] = 1
        unvisited = sorted(a.args[0] for a in s.atoms if a.predicate == "seeNonVisitedDoor")
        visited = sorted(a.args[0] for a in s.atoms if a.predicate == "seeVisitedDoor")
        valid = set(info.get("valid_behaviors", ()))
        actions: list[Atom | None] = [None] * self.action_space.n
        actions[0], actions[1] = FIND_DOOR, EXPLORATION
        next_places = sorted(a.args[0] for a in s.atoms if a.predicate == "seeNextPlace")
        if next_places:
            actions[2] = Atom("goToNextPlace", (next_places[0],))
        slots = [(d, False) for d in unvisited] + [(d, True) for d in visited]
        for i, (door, was_visited) in enumerate(slots[: self.max_doors]):
            x[self._door_offset + 2 * i] = 1
            x[self._door_offset + 2 * i + 1] = int(was_visited)
            actions[3 + i] = Atom("goToDoor", (door,))
        self._actions = actions
        self._mask = np.array([a is not None and a in valid for a in actions], dtype=bool)
        return x

    def action_masks(self) -> np.ndarray:
        """Which actions are applicable now (a copy)."""
        return self._mask.copy()

    def behavior_of(self, action: int) -> Atom | None:
        """The ground behavior that ``action`` stands for now, or ``None``."""
        return self._actions[int(action)]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        info = dict(info)
        x = self._encode(obs, info)
        info["action_mask"] = self.action_masks()
        return x, info

    def step(self, action: int):
        index = int(action)
        if not 0 <= index < self.action_space.n:
            raise ValueError(f"FlatFeatures: action {action} outside 0..{self.action_space.n - 1}")
        behavior = self._actions[index]
        if behavior is None:
            behavior = Atom("goToNextPlace" if index == 2 else "goToDoor", (UNBOUND,))
        obs, reward, terminated, truncated, info = self.env.step(behavior)
        info = dict(info)
        x = self._encode(obs, info)
        info["action_mask"] = self.action_masks()
        return x, reward, terminated, truncated, info
