"""Speed of the world, measured as ratios against a bare pymunk step of the same space.

Figures from one run (``wrra bench world`` and ``benchmarks/bench_world.py`` print
them):

* the reference: one bare ``space.step`` of the world's own space (walls, furniture,
  the robot and its drive joints), nothing else, averaged over states taken along
  the behavior cycle below; beside it, the same step without pymunk's Python wrapper
  (chipmunk's ``cpSpaceStep``, what :func:`wrra.envs.world.physics_step` calls in a
  tick), as a ratio to it;
* one world tick without sensors and one with every sensor at its configured rate,
  replaying the velocity commands of the behavior cycle below;
* whole behaviors on a preset: an oracle-like cycle of ``find_door``,
  ``go_to_door``, ``pass_door`` and ``explore`` through the house, reset to the start
  whenever the route ends; its ratio is to the bare steps of the ticks it ran;
* optionally, env steps per second of ``gymnasium.vector.AsyncVectorEnv`` with two
  workers against one env in this process.
"""

from __future__ import annotations

import functools
import pickle
import time
from typing import Any

import gymnasium
import numpy as np

from wrra.envs.config import WorldConfig
from wrra.envs.hlc import Controller
from wrra.envs.layout import HouseLayout
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import load_preset
from wrra.envs.world import World, physics_step
from wrra.navigation.flat_features import FlatFeatures

__all__ = ["lockstep_ceiling", "run_world_benchmark"]

#: The bare-step reference is timed at a state every this many ticks of the cycle.
_REFERENCE_EVERY = 50


def _time_per_call(fn: Any, calls: int, repeats: int, *args: Any) -> float:
    """Best-of-``repeats`` seconds per call of ``fn(*args)`` over ``calls`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(*args)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def _behavior_cycle(world: Any, layout: HouseLayout, route: tuple[str, ...]) -> list[Any]:
    """One pass along ``route``: per door find it, go to it, pass it, explore."""

    robot = Controller(world)
    results = []
    for door in route:
        room = world.current_room()
        others = frozenset(d.id for d in layout.doors if room in d.rooms and d.id != door)
        results.append(robot.find_door(ignore=others))
        results.append(robot.go_to_door(door))
        results.append(robot.pass_door(door))
        results.append(robot.explore())
    return results


def _no_sensors(config: WorldConfig) -> WorldConfig:
    """``config`` with every sensor so slow that none reads during a benchmark."""
    slow = 1e-9
    return config.replace(
        object_camera_rate_hz=slow,
        door_camera_rate_hz=slow,
        laser_rate_hz=slow,
        odometer_rate_hz=slow,
    )


def _replay_ticks(snapshot: bytes, commands: list[tuple[float, float]], repeats: int) -> float:
    """Best-of-``repeats`` seconds per tick replaying ``commands`` on a pickled world."""
    best = float("inf")
    for _ in range(repeats):
        replay = pickle.loads(snapshot)
        step = replay.tick
        t0 = time.perf_counter()
        for v, w in commands:
            step(v, w)
        best = min(best, (time.perf_counter() - t0) / len(commands))
    return best


class _StepClock(gymnasium.Wrapper):
    """Counts the CPU seconds its env spends in ``step`` and ``reset`` (read in a
    vector env's worker through ``get_attr("cpu_s")``)."""

    def __init__(self, env: gymnasium.Env) -> None:
        super().__init__(env)
        self.cpu_s = 0.0

    def step(self, action: Any) -> Any:
        t0 = time.process_time()
        out = self.env.step(action)
        self.cpu_s += time.process_time() - t0
        return out

    def reset(self, **kwargs: Any) -> Any:
        t0 = time.process_time()
        out = self.env.reset(**kwargs)
        self.cpu_s += time.process_time() - t0
        return out


def _make_flat_env(env_id: str) -> gymnasium.Env:
    return _StepClock(FlatFeatures(gymnasium.make(env_id)))


def lockstep_ceiling(durations: np.ndarray) -> float:
    """The speed-up two lockstep workers can reach at most with these step times.

    ``AsyncVectorEnv.step`` returns when both workers finished, so a vector step
    costs the longer of two env steps; pairing the measured steps two by two gives
    ``2 * mean(step) / mean(max(pair))``.
    """
    n = len(durations) // 2 * 2
    if n < 2:
        return 2.0
    pairs = durations[:n].reshape(-1, 2)
    return float(2.0 * pairs.mean() / pairs.max(axis=1).mean())


def _vector_rows(env_id: str, steps: int, seed: int) -> list[dict[str, Any]]:
    """Env steps per second: one env here, and AsyncVectorEnv with two workers.

    Besides the two rates, the rows say what bounds the second: the lockstep ceiling
    from the one env's step times (``AsyncVectorEnv`` waits for the slower worker
    every step, and a step is a whole behavior, from a few ticks to a thousand), and
    the share of two cores the workers got (``cpu_share``: their CPU seconds over
    twice the wall time; below 1 when other processes held the cores).
    """
    rng = np.random.default_rng(seed)

    def choose(mask: np.ndarray) -> int:
        return int(rng.choice(np.flatnonzero(mask))) if mask.any() else 0

    env = _make_flat_env(env_id)
    _, info = env.reset(seed=seed)
    durations = np.empty(steps)
    t_start = time.perf_counter()
    for i in range(steps):
        t0 = time.perf_counter()
        _, _, term, trunc, info = env.step(choose(info["action_mask"]))
        if term or trunc:
            _, info = env.reset()
        durations[i] = time.perf_counter() - t0
    one = steps / (time.perf_counter() - t_start)
    env.close()
    vec = gymnasium.vector.AsyncVectorEnv([functools.partial(_make_flat_env, env_id)] * 2)
    try:
        _, infos = vec.reset(seed=seed)
        vec.step(np.array([choose(m) for m in infos["action_mask"]]))  # workers warm
        cpu0 = sum(vec.get_attr("cpu_s"))
        t0 = time.perf_counter()
        for _ in range(steps // 2):
            _, _, _, _, infos = vec.step(np.array([choose(m) for m in infos["action_mask"]]))
        wall = time.perf_counter() - t0
        cpu = sum(vec.get_attr("cpu_s")) - cpu0
        two = 2 * (steps // 2) / wall
    finally:
        vec.close()
    return [
        {"case": f"{env_id} env steps/s, one env", "steps_per_s": one, "ratio": 1.0},
        {
            "case": "AsyncVectorEnv, 2 workers",
            "steps_per_s": two,
            "ratio": two / one,
            "cpu_share": cpu / (2.0 * wall),
        },
        {
            "case": "AsyncVectorEnv, 2 workers: lockstep ceiling from one env's step times",
            "ratio": lockstep_ceiling(durations),
        },
    ]


def run_world_benchmark(
    preset: str | HouseLayout = "paper",
    config: WorldConfig | None = None,
    *,
    ticks: int = 4000,
    behaviors: int = 400,
    repeats: int = 3,
    seed: int = 0,
    vector_steps: int = 0,
) -> list[dict[str, Any]]:
    """Measure a bare pymunk step, a world tick and whole behaviors in one run.

    Args:
        preset: A preset name or a layout.
        config: World parameters (defaults when ``None``).
        ticks: Steps or ticks timed per repeat.
        behaviors: Behaviors run for the behavior rate (at least).
        repeats: Timing repeats; the best one is kept.
        seed: Seed of the world's generator.
        vector_steps: Env steps timed for the AsyncVectorEnv rows (none when 0).

    Returns:
        Rows with ``case``, ``us_per_call``, ``ratio`` (to the bare ``space.step``,
        one per physics sub-step of a tick; for behaviors to the bare steps of their
        ticks) and, for behaviors,
        ``behaviors_per_s``, ``ticks_per_behavior`` and ``outcomes``; then the
        vector rows with ``steps_per_s`` and ``ratio`` (to one env).
    """

    layout = load_preset(preset) if isinstance(preset, str) else preset
    cfg = config if config is not None else WorldConfig()

    route = oracle_route(layout).doors
    snapshot = pickle.dumps(World(layout, cfg, rng=np.random.default_rng(seed)))
    quiet = pickle.dumps(World(layout, _no_sensors(cfg), rng=np.random.default_rng(seed)))

    # World ticks: replay the velocity commands of a behavior cycle (turning in place
    # and driving, in the proportions the behaviors use), timing only the ticks.
    recorder = pickle.loads(snapshot)
    commands: list[tuple[float, float]] = []
    record = recorder.tick
    recorder.tick = lambda v, w: (commands.append((v, w)), record(v, w))[1]  # type: ignore[method-assign]
    _behavior_cycle(recorder, layout, route)
    states: list[bytes] = []
    walker = pickle.loads(snapshot)
    for i, (v, w) in enumerate(commands):
        if i % _REFERENCE_EVERY == 0:
            states.append(pickle.dumps(walker))
        walker.tick(v, w)
    # Reference: bare steps of the same space at states along that cycle (a step's
    # cost depends on what lies near the robot), each continuing the robot's motion.
    h = cfg.dt_s / cfg.substeps
    calls = max(1, ticks // len(states))

    def reference(step_of: Any) -> float:
        per_state = []
        for state in states:
            step = step_of(pickle.loads(state).space)
            step()  # the first step of a rebuilt space also builds its spatial index
            per_state.append(_time_per_call(step, calls, repeats))
        return float(np.mean(per_state))

    bare = reference(lambda space: functools.partial(space.step, h))
    raw = reference(lambda space: physics_step(space, h))
    tick = _replay_ticks(snapshot, commands, repeats)
    tick_quiet = _replay_ticks(quiet, commands, repeats)
    _behavior_cycle(pickle.loads(snapshot), layout, route)  # warm the planner caches
    best_rate, ticks_per, outcomes = 0.0, 0.0, {}
    for _ in range(repeats):
        done, n_ticks, elapsed, counts = 0, 0, 0.0, {}
        while done < behaviors:
            world = pickle.loads(snapshot)
            t0 = time.perf_counter()
            results = _behavior_cycle(world, layout, route)
            elapsed += time.perf_counter() - t0
            done += len(results)
            n_ticks += sum(r.ticks for r in results)
            for r in results:
                counts[r.outcome.value] = counts.get(r.outcome.value, 0) + 1
        rate = done / elapsed
        if rate > best_rate:
            best_rate, ticks_per, outcomes = rate, n_ticks / done, counts
    # Every ratio counts one bare step per physics sub-step of the ticks it covers.
    per_tick = bare * cfg.substeps
    rows = [
        {"case": "bare space.step", "us_per_call": bare * 1e6, "ratio": 1.0},
        {
            "case": "bare cpSpaceStep (the step inside a tick, without pymunk's wrapper)",
            "us_per_call": raw * 1e6,
            "ratio": raw / bare,
        },
        {
            "case": f"world tick ({cfg.substeps} substep, no sensors)",
            "us_per_call": tick_quiet * 1e6,
            "ratio": tick_quiet / per_tick,
        },
        {
            "case": f"world tick ({cfg.substeps} substep, sensors at rates)",
            "us_per_call": tick * 1e6,
            "ratio": tick / per_tick,
        },
        {
            "case": f"behavior on {layout.name!r} (ratio to its ticks' bare steps)",
            "us_per_call": 1e6 / best_rate,
            "ratio": (1.0 / best_rate) / (per_tick * ticks_per),
            "behaviors_per_s": best_rate,
            "ticks_per_behavior": ticks_per,
            "outcomes": outcomes,
        },
    ]
    if vector_steps:
        rows += _vector_rows("wrra/PaperHouse-v0", vector_steps, seed)
    return rows
