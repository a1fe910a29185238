"""Speed of the world, measured as ratios against a bare pymunk step of the same space.

Three figures from one run (``benchmarks/bench_world.py`` prints them):

* the reference: one bare ``space.step`` of the world's own space (walls, furniture
  and the robot with its velocity function), nothing else;
* one world tick with every sensor at its configured rate, replaying the velocity
  commands of the behavior cycle below (turning in place and driving);
* whole behaviors on a preset: an oracle-like cycle of ``find_door``,
  ``go_to_door``, ``pass_door`` and ``explore`` through the house, reset to the start
  whenever the route ends.
"""

from __future__ import annotations

import pickle
import time
from typing import Any

import numpy as np

from wrra.envs.config import WorldConfig
from wrra.envs.layout import HouseLayout

__all__ = ["run_world_benchmark"]


def _time_per_call(fn: Any, calls: int, repeats: int) -> float:
    """Best-of-``repeats`` seconds per call of ``fn`` over ``calls`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def _behavior_cycle(world: Any, layout: HouseLayout, route: tuple[str, ...]) -> list[Any]:
    """One pass along ``route``: per door find it, go to it, pass it, explore."""
    results = []
    for door in route:
        room = world.current_room()
        others = frozenset(d.id for d in layout.doors if room in d.rooms and d.id != door)
        results.append(world.find_door(ignore=others))
        results.append(world.go_to_door(door))
        results.append(world.pass_door(door))
        results.append(world.explore())
    return results


def run_world_benchmark(
    preset: str | HouseLayout = "paper",
    config: WorldConfig | None = None,
    *,
    ticks: int = 4000,
    behaviors: int = 400,
    repeats: int = 3,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """Measure a bare pymunk step, a world tick and whole behaviors in one run.

    Args:
        preset: A preset name or a layout.
        config: World parameters (defaults when ``None``).
        ticks: Steps or ticks timed per repeat.
        behaviors: Behaviors run for the behavior rate (at least).
        repeats: Timing repeats; the best one is kept.
        seed: Seed of the world's generator.

    Returns:
        Rows with ``case``, ``us_per_call``, ``ratio`` (to the bare step) and, for
        behaviors, ``behaviors_per_s``, ``ticks_per_behavior`` and ``outcomes``.
    """
    from wrra.envs.oracle import oracle_route
    from wrra.envs.presets import load_preset
    from wrra.envs.world import World

    layout = load_preset(preset) if isinstance(preset, str) else preset
    cfg = config if config is not None else WorldConfig()

    # Reference: a bare step of the same space, the robot turning in place.
    ref_world = World(layout, cfg, rng=np.random.default_rng(seed))
    ref_world._drive.w = cfg.max_angular_speed_radps
    space, h = ref_world.space, cfg.dt_s / cfg.substeps
    bare = _time_per_call(lambda: space.step(h), ticks, repeats)

    route = oracle_route(layout).doors
    start = World(layout, cfg, rng=np.random.default_rng(seed))
    snapshot = pickle.dumps(start)

    # World ticks: replay the velocity commands of a behavior cycle (turning in place
    # and driving, in the proportions the behaviors use), timing only the ticks.
    recorder = pickle.loads(snapshot)
    commands: list[tuple[float, float]] = []
    record = recorder.tick
    recorder.tick = lambda v, w: (commands.append((v, w)), record(v, w))[1]  # type: ignore[method-assign]
    _behavior_cycle(recorder, layout, route)
    best_tick = float("inf")
    for _ in range(repeats):
        replay = pickle.loads(snapshot)
        step = replay.tick
        t0 = time.perf_counter()
        for v, w in commands:
            step(v, w)
        best_tick = min(best_tick, (time.perf_counter() - t0) / len(commands))
    tick = best_tick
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
    rows = [
        {"case": "bare space.step", "us_per_call": bare * 1e6, "ratio": 1.0},
        {
            "case": f"world tick ({cfg.substeps} substep, sensors at rates)",
            "us_per_call": tick * 1e6,
            "ratio": tick / bare,
        },
        {
            "case": f"behavior on {layout.name!r}",
            "us_per_call": 1e6 / best_rate,
            "ratio": (1.0 / best_rate) / bare,
            "behaviors_per_s": best_rate,
            "ticks_per_behavior": ticks_per,
            "outcomes": outcomes,
        },
    ]
    return rows
