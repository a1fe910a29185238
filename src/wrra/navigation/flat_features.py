"""Flat features of navigation situations, for agents that need fixed-size vectors."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from wrra.navigation.vocabulary import EXPLORATION, FIND_DOOR, PREDICATE_ORDER
from wrra.relational.logic import Atom, Situation
from wrra.relational.wrappers import UNBOUND

__all__ = ["FlatFeatures"]

_OWN_ENCODING = frozenset({"inRoom", "seeNonVisitedDoor", "seeVisitedDoor"})


class FlatFeatures(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """A fixed-length binary observation and ``Discrete`` actions for flat agents.

    Observation (``MultiBinary(n)``, int8), in this order:

    - ``inRoom(r)`` one-hot over the room constants (``rooms``);
    - one bit per other predicate (:attr:`FLAGS`: ``inTargetRoom``, ``nonTargetRoom``,
      ``inUnknownRoom``, ``seeDoors``, ``seeNoDoors``, ``notAllDoorsVisited``,
      ``allDoorsVisited``, ``seeNextPlace``), set when an atom of it holds;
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

    #: One bit per predicate that holds anywhere in the situation: every predicate
    #: of the vocabulary but those with their own encoding (rooms and door slots).
    FLAGS: tuple[str, ...] = tuple(p for p in PREDICATE_ORDER if p not in _OWN_ENCODING)

    def __init__(
        self, env: gymnasium.Env, max_doors: int = 6, rooms: tuple[str, ...] | None = None
    ) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self, max_doors=max_doors, rooms=rooms)
        gymnasium.Wrapper.__init__(self, env)
        if max_doors < 1:
            raise ValueError(f"FlatFeatures: max_doors must be >= 1, got {max_doors}")
        if rooms is None:
            # Only here: the knowledge base loads rdflib, and importing the
            # vocabulary (which every ``import wrra`` does) must stay light.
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
