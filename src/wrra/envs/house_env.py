"""The Gymnasium environment: a robot looking for a room of a target type in a house."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from wrra.envs.config import WorldConfig
from wrra.envs.generator import FAMILIES, generate_layout
from wrra.envs.hlc import Controller
from wrra.envs.layout import HouseLayout
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import load_layout
from wrra.envs.robot import EstimatedPose
from wrra.envs.world import World
from wrra.errors import ConfigError
from wrra.kb import OmicsKB
from wrra.navigation.spaces import BehaviorSpace, SituationSpace
from wrra.navigation.vocabulary import parse_behavior
from wrra.perception import FrameLog, PoseEstimator, SituationInference
from wrra.perception.detections import BehaviorResult
from wrra.relational.logic import Atom, Situation

__all__ = ["HouseEnv", "Rewards"]

_RESET_OPTIONS = frozenset({"layout", "target", "house"})


# Argument checks of the constructor and reset(): wrong types fail here, named, instead
# of being coerced (int("60")) or failing later in the episode.
def _is_number(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_count(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _check_arguments(family: object, houses: object, max_behaviors: object, rewards: object):
    if houses is not None:
        if not _is_count(houses) or houses < 1:
            raise ConfigError(f"HouseEnv: houses must be an integer >= 1, got {houses!r}")
        if family is None:
            raise ConfigError("HouseEnv: houses= needs family=")
    if not _is_count(max_behaviors) or max_behaviors < 1:
        raise ConfigError(f"HouseEnv: max_behaviors must be an integer >= 1, got {max_behaviors!r}")
    if rewards is not None and not isinstance(rewards, Rewards):
        raise ConfigError(
            f"HouseEnv: rewards must be a Rewards(...), got {type(rewards).__name__} {rewards!r}"
        )


def _reset_options(options: object) -> dict[str, Any]:
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ConfigError(
            f"HouseEnv.reset: options must be a mapping (dict), got {type(options).__name__}"
        )
    options = dict(options)
    unknown = sorted(set(options) - _RESET_OPTIONS, key=repr)
    if unknown:
        raise ConfigError(
            f"HouseEnv.reset: unknown option(s) {unknown}; expected {sorted(_RESET_OPTIONS)}"
        )
    house = options.get("house")
    if house is not None and (not _is_count(house) or house < 0):
        raise ConfigError(
            f"HouseEnv.reset: options['house'] must be an integer >= 0, got {house!r}"
        )
    target = options.get("target")
    if target is not None and not isinstance(target, str):
        raise ConfigError(f"HouseEnv.reset: options['target'] must be a room class, got {target!r}")
    return options


@dataclass(frozen=True, slots=True)
class Rewards:
    """Reward components; each step's components are also reported in ``info["reward_terms"]``."""

    behavior_cost: float = 1.0
    """Paid for every step (one behavior), so shorter searches earn more."""
    invalid_penalty: float = 1.0
    """Paid on top of ``behavior_cost`` for a well-formed behavior that is not applicable."""
    success_reward: float = 10.0
    """Earned when the robot infers the target room and truly is in a room of that type."""
    wrong_belief_penalty: float = 10.0
    """Paid when the robot infers the target room but is elsewhere (the episode fails)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not _is_number(value) or not math.isfinite(value) or value < 0:
                raise ConfigError(f"Rewards.{f.name}: expected a finite number >= 0, got {value!r}")


class HouseEnv(gymnasium.Env[Situation, Atom]):
    """A robot searches a house for a room of a target type (Kitchen, BedRoom, ...).

    ## Description
    The Web-based Relational Robotic Architecture of *Probabilistic Relational
    Reasoning in Semantic Robot Navigation*: a wheeled robot in a 2D house simulated
    with pymunk sees objects and doors with semantic cameras, infers the type of the
    place it is in from commonsense knowledge (OMICS, KnowRob's probabilities, the
    product rule) and builds a semantic map. One step runs one whole behavior (many
    physics ticks) through the high- and low-level controllers, then perceives. The
    episode is a relational MDP whose states are ground situations.

    ## Action Space
    A ground behavior (:class:`~wrra.navigation.spaces.BehaviorSpace`): an ``Atom`` or
    its text, one of ``findDoor()``, ``goToDoor(d)``, ``goToNextPlace(p)``,
    ``exploration()``. The applicable ones are in ``info["valid_behaviors"]``. A
    well-formed behavior that is not applicable now is a no-op step with a penalty and
    ``info["invalid_behavior"] = True``; a malformed one raises ``ValueError``.

    ## Observation Space
    A ground :class:`~wrra.relational.logic.Situation`
    (:class:`~wrra.navigation.spaces.SituationSpace`): the conjunction of the true
    atoms, e.g. ``inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧
    notAllDoorsVisited()``. Use :class:`~wrra.relational.wrappers.AbstractSituations`
    for abstract situations and :class:`~wrra.navigation.flat_features.FlatFeatures` for a
    fixed-length binary vector.

    ## Relational vocabulary
    | atom | true when |
    |---|---|
    | ``inRoom(r)`` | ``r`` is the likeliest room type of the place's objects, at P >= 0.5 |
    | ``inTargetRoom()`` | ``inRoom`` of the target type: the episode ends (not at reset) |
    | ``nonTargetRoom(r)`` | ``inRoom(r)`` holds and ``r`` is not the target type |
    | ``uncertainRoom()`` | the place has objects, none of its types at P >= 0.5 |
    | ``inUnknownRoom()`` | no object has been placed in the current place yet |
    | ``seeDoors()`` / ``seeNoDoors()`` | the door camera sees at least one / no door of the place |
    | ``seeNonVisitedDoor(d)`` | door ``d`` is seen and has not been passed through |
    | ``seeVisitedDoor(d)`` | door ``d`` is seen and has been passed through |
    | ``notAllDoorsVisited()``, ``allDoorsVisited()`` | some / no known door is unvisited |
    | ``seeNextPlace(p)`` | at a door, the robot sees the adjacent place ``p`` through it |
    | ``targetLikelyBehind(d)`` | a door ``d`` of the place (in view or not): target P >= 0.5 |
    | ``targetUnlikelyBehind(d)`` | a door ``d`` of the place: another type P >= 0.5 beyond it |
    | ``findDoor()`` | behavior: search the room until the door camera sees a new door |
    | ``goToDoor(d)`` | behavior: drive to the front of door ``d`` |
    | ``goToNextPlace(p)`` | behavior: pass through the door into the adjacent place ``p`` |
    | ``exploration()`` | behavior: look around the room for objects |

    Objects are assigned to places from sensed data only: each detection is placed
    from the pose estimate of its frame and its range and bearing, and lies in the
    place beyond a door when its line of sight crosses that door's gap (see
    :mod:`wrra.perception.placement`); with false detections configured, an object
    counts once seen in two frames, so at reset the robot stands still until its
    cameras have read that many frames (a few ticks, no path): the first situation
    holds what a look from the start confirms, as it does without false detections.
    The beyond-the-door atoms rest on the objects
    glimpsed through ``d``, for each door seen from the place (in view now or
    before). ``info["atom_probabilities"]`` gives each
    atom's probability; ``info["places"]`` every place's belief, glimpsed places
    included; ``info["pose_estimate"]`` the robot's pose estimate (odometry
    corrected at door markers, :attr:`pose_estimator`).

    The thresholds are ``BELIEF_THRESHOLD`` and ``BEHIND_THRESHOLD`` of
    :mod:`wrra.perception.situation_inference`. A start that looks like the target
    room says ``uncertainRoom()``: the episode never ends at reset.

    ## Rewards
    Each step costs ``behavior_cost`` (1); an inapplicable behavior costs
    ``invalid_penalty`` (1) more. Inferring the target room while truly in a room of
    the target type earns ``success_reward`` (10); inferring it anywhere else costs
    ``wrong_belief_penalty`` (10). See :class:`Rewards`; the terms of each step are
    in ``info["reward_terms"]``.

    ## Starting State
    The layout's start pose. ``wrra/PaperHouse-v0`` is the paper's house (start in
    the living room, target Kitchen); ``wrra/House-v0`` and ``wrra/HouseEval-v0`` draw
    a generated house of the ``train`` or ``eval`` family per reset.

    ## Episode End
    Terminated when the robot infers ``inTargetRoom()``; ``info["success"]`` is true
    only if the robot truly is in a room of the target type. Truncated after
    ``max_behaviors`` steps. ``reset`` never returns a terminal situation; ``step``
    after termination raises ``RuntimeError`` (call ``reset``).

    ## Behavior failures
    ``info["outcome"]`` is ``"succeeded"``, ``"failed"`` or ``"timed_out"`` (``None``
    after a reset or an inapplicable behavior); ``info["failure"]`` says why a behavior
    did not succeed (see :data:`wrra.envs.hlc.FAILURES`):

    | reason | meaning |
    |---|---|
    | ``timeout`` | the behavior's tick limit was reached |
    | ``blocked`` | progress stopped and every recovery (back off, rotate, replan) failed |
    | ``no_route`` | the local costmap holds no free path to the goal, even after clearing it |
    | ``not_visible`` | the door was not seen in this place |
    | ``not_at_door`` | ``goToNextPlace`` needs the robot at the front of the door, facing it |
    | ``missed`` | the drive ended, but not at the front of the door |
    | ``not_through`` | the robot did not get beyond the door |
    | ``no_door`` | ``findDoor`` saw no door that is new or not ignored |
    | ``nothing_seen`` | ``exploration`` saw no object |

    The behaviors plan on what the robot sensed in the current place (laser hits and
    door detections), steering by the pose source handed to their
    :class:`~wrra.envs.hlc.Controller` (``env.controller``); ``env.last_result`` is
    the last behavior's :class:`~wrra.perception.detections.BehaviorResult`.

    ## Arguments
    - ``layout``: a preset name, a JSON path or a :class:`HouseLayout` (fixed house).
    - ``family``: ``"train"`` or ``"eval"`` (a generated house per reset); exactly one
      of ``layout`` and ``family``.
    - ``houses``: with ``family``, draw from the first ``houses`` houses only.
    - ``target``: a room class overriding the layout's target.
    - ``max_behaviors``: steps before truncation (default 60).
    - ``world_config``: a :class:`~wrra.envs.config.WorldConfig`, a dict of overrides
      or a noise preset name (``"ideal"``, ``"realistic"``, ``"hard"``; see
      :meth:`WorldConfig.preset`). ``wrra/House-v0`` and ``wrra/HouseEval-v0``
      default to ``"realistic"``, ``wrra/PaperHouse-v0`` to ``"ideal"``.
    - ``rewards``: a :class:`Rewards`.
    - ``render_mode``: ``"rgb_array"`` or ``"human"`` (needs the ``render`` extra).

    ``reset(options=...)`` takes ``layout`` (preset name, JSON path or HouseLayout),
    ``target`` (room class) and ``house`` (index in the family).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 2}

    def __init__(
        self,
        layout: str | Path | HouseLayout | None = None,
        family: str | None = None,
        houses: int | None = None,
        target: str | None = None,
        max_behaviors: int = 60,
        world_config: Any = None,
        rewards: Rewards | None = None,
        render_mode: str | None = None,
    ) -> None:

        if (layout is None) == (family is None):
            raise ValueError("HouseEnv: give exactly one of layout= and family=")
        if family is not None and family not in FAMILIES:
            raise ValueError(f"HouseEnv: family={family!r}; expected one of {FAMILIES}")
        _check_arguments(family, houses, max_behaviors, rewards)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"HouseEnv: render_mode={render_mode!r}; expected one of "
                f"{self.metadata['render_modes']}"
            )
        if world_config is None:
            world_config = WorldConfig()
        elif isinstance(world_config, str):
            world_config = WorldConfig.preset(world_config)
        elif isinstance(world_config, dict):
            world_config = WorldConfig.from_dict(world_config)
        elif not isinstance(world_config, WorldConfig):
            raise TypeError("HouseEnv: world_config must be a WorldConfig, a dict or a preset name")
        self._layout_spec = layout
        self._fixed_layout = None if layout is None else self._load_layout(layout)
        self.family = family
        self.houses = None if houses is None else int(houses)
        self.target_override = target
        self.max_behaviors = int(max_behaviors)
        self.world_config = world_config
        self.rewards = rewards or Rewards()
        self.render_mode = render_mode
        n_doors = 8 if self._fixed_layout is None else max(8, len(self._fixed_layout.doors))
        self.observation_space = SituationSpace()
        self.action_space = BehaviorSpace(max_doors=n_doors, max_places=2 * n_doors)
        self.layout: HouseLayout | None = None
        self.world = None
        self.controller = None
        self.last_result: BehaviorResult | None = None
        self._driven = 0.0
        self.perception = None
        self._situation = Situation()
        self._n_behaviors = 0
        self._route_length = 0.0
        self._done = False
        self._window = None

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _load_layout(spec: str | Path | HouseLayout) -> HouseLayout:

        return load_layout(spec)

    def _choose_layout(self, options: dict[str, Any]) -> HouseLayout:
        if "layout" in options:
            return self._load_layout(options["layout"])
        if self._fixed_layout is not None:
            return self._fixed_layout

        if "house" in options:
            house = int(options["house"])
        else:
            high = self.houses if self.houses is not None else 2**31 - 1
            house = int(self.np_random.integers(high))
        return generate_layout(house, family=self.family)

    def _retarget(self, layout: HouseLayout, target: str | None) -> HouseLayout:
        if target is None or target == layout.target:
            return layout
        from dataclasses import replace

        changed = replace(layout, target=target)
        changed.validate()
        return changed

    @property
    def situation(self) -> Situation:
        """The current ground situation."""
        return self._situation

    @property
    def semantic_map(self):
        """The semantic map built so far (see :mod:`wrra.perception.semantic_map`)."""
        if self.perception is None:
            raise RuntimeError("HouseEnv: call reset() before reading the semantic map")
        return self.perception.semantic_map

    @property
    def route_length(self) -> float:
        """Metres of the shortest straight-line door route to the target room (a lower
        bound on any path; SPL uses the oracle's driven path, see
        :func:`wrra.baselines.agents.oracle_path_length`)."""
        return self._route_length

    def valid_behaviors(self) -> tuple[Atom, ...]:
        """The behaviors applicable now, sorted by their text."""
        return self.perception.valid_behaviors() if self.perception is not None else ()

    def _true_room_class(self) -> str | None:
        room_id = self.world.current_room()
        return None if room_id is None else self.layout.room(room_id).room_class

    def _info(self, result: BehaviorResult | None, invalid: bool, terms: dict[str, float]):
        p = self.perception
        true_id = self.world.current_room()
        true_class = None if true_id is None else self.layout.room(true_id).room_class
        return {
            "valid_behaviors": p.valid_behaviors(),
            "believed_room": p.believed_room,
            "posterior": dict(p.posterior),
            "true_room": true_class,
            "true_room_id": true_id,
            "place": p.current_place,
            "target": self.layout.target,
            "layout": self.layout.name,
            "success": bool(p.is_terminal and true_class == self.layout.target),
            "outcome": None if result is None else result.outcome.value,
            "failure": None if result is None else result.failure,
            "invalid_behavior": invalid,
            "ticks": 0 if result is None else result.ticks,
            "seconds": 0.0 if result is None else result.seconds,
            # Metres truly driven (SPL's p); the result's own figure is the robot's
            # estimate from its pose source.
            "path_length": 0.0 if result is None else self._driven,
            "behaviors": self._n_behaviors,
            "total_ticks": self.world.total_ticks,
            "total_path_length": self.world.path_length,
            "route_length": self._route_length,
            "reward_terms": dict(terms),
            "atom_probabilities": {str(a): q for a, q in p.atom_probabilities.items()},
            "places": p.places(),
            "pose_estimate": p.pose_estimate,
        }

    # ---------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = _reset_options(options)
        layout = self._choose_layout(options)
        layout = self._retarget(layout, options.get("target", self.target_override))
        self.layout = layout
        world_seed = int(self.np_random.integers(2**63 - 1))
        self.world = World(layout, self.world_config, rng=np.random.default_rng(world_seed))
        self.perception = SituationInference(
            OmicsKB.load(),
            target=layout.target,
            pose_estimator=PoseEstimator.from_config(self.world_config),
            # With false detections, an object counts once seen in two frames.
            min_sightings=2 if self.world_config.false_detection_rate > 0 else 1,
        )
        # The behaviors steer by the odometer seen through perception's estimate, which
        # door markers correct (exact under "ideal" noise).
        self.controller = Controller(
            self.world, EstimatedPose(self.world, self.perception.estimator)
        )
        self.last_result = None
        log = self._sensor_log()
        percept = self.world.sense()
        looks = 1
        while looks < self.perception.min_sightings:
            # An object counts once seen in min_sightings frames: the first look is
            # that many camera frames, standing still.
            if self.world.tick(0.0, 0.0) and log[-1].objects is not None:
                looks += 1
                percept = self.world.percept()
        self._situation = self.perception.reset(percept, self._drain(log))
        self._done = False
        self._n_behaviors = 0
        self._route_length = float(oracle_route(layout).length)
        info = self._info(None, False, {})
        if self.render_mode == "human":
            self.render()
        return self._situation, info

    def step(self, action: Atom | str):
        if self.perception is None:
            raise RuntimeError("HouseEnv: call reset() before step()")
        if self._done:
            raise RuntimeError(
                "HouseEnv: the episode has terminated (the robot inferred the target "
                "room); call reset() before step()"
            )
        behavior = parse_behavior(action)
        self._n_behaviors += 1
        terms = {"behavior": -self.rewards.behavior_cost}
        valid = self.perception.valid_behaviors()
        result = None
        invalid = behavior not in valid
        if invalid:
            terms["invalid"] = -self.rewards.invalid_penalty
        else:
            driven = self.world.path_length
            # The estimate folds each frame as it is read, so the behavior steers by
            # a pose corrected at every door marker in view.
            log = self._sensor_log(FrameLog(self.perception.estimator))
            result = self._run(behavior)
            self._driven = self.world.path_length - driven
            self._situation = self.perception.update(behavior, result, self._drain(log))
        self.last_result = result
        terminated = self.perception.is_terminal
        self._done = terminated
        if terminated:
            if self._true_room_class() == self.layout.target:
                terms["success"] = self.rewards.success_reward
            else:
                terms["wrong_belief"] = -self.rewards.wrong_belief_penalty
        truncated = (not terminated) and self._n_behaviors >= self.max_behaviors
        reward = float(sum(terms.values()))
        info = self._info(result, invalid, terms)
        info["behavior"] = behavior
        if self.render_mode == "human":
            self.render()
        return self._situation, reward, terminated, truncated, info

    def _sensor_log(self, log: list | None = None) -> list:
        """Start recording the sensor frames (perception reads every one of them)."""
        sensors = self.world._sensors
        sensors.log = [] if log is None else log
        return sensors.log

    def _drain(self, log: list) -> list:
        frames = list(log)
        log.clear()
        return frames

    @property
    def pose_estimator(self):
        """The robot's pose estimate (:class:`~wrra.perception.PoseEstimator`):
        odometry corrected at door markers, exact under ``"ideal"`` noise."""
        if self.perception is None:
            raise RuntimeError("HouseEnv: call reset() before reading the pose estimate")
        return self.perception.estimator

    def _run(self, behavior: Atom) -> BehaviorResult:
        name = behavior.predicate
        if name == "findDoor":
            # Look for a door that is not in view now, so that repeated findDoor()
            # cycles through the room's doors (known ones included).
            return self.controller.find_door(ignore=frozenset(self.perception.doors_seen))
        if name == "goToDoor":
            return self.controller.go_to_door(behavior.args[0])
        if name == "goToNextPlace":
            return self.controller.pass_door(self.perception.door_to(behavior.args[0]))
        return self.controller.explore()

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("HouseEnv.render() called without a render_mode")
            return None
        if self.world is None:
            raise RuntimeError("HouseEnv: call reset() before render()")
        from wrra.envs.render import render_episode

        frame = render_episode(self.world, self.perception)
        if self.render_mode == "rgb_array":
            return frame
        from wrra.envs.render import HumanWindow

        if self._window is None:
            self._window = HumanWindow(title="wrra")
        self._window.show(frame, fps=self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_window"] = None
        if self.world is not None:
            # The odometer integrates motion; a rebuilt world must continue from it.
            state["_sensor_state"] = self.world._sensors.state()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        sensor_state = state.pop("_sensor_state", None)
        self.__dict__.update(state)
        if sensor_state is not None:
            self.world._sensors.restore(sensor_state)
