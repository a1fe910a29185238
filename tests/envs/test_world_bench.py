"""The world benchmark runs end to end and reports every figure (timings are not
asserted: they are ratios for the benchmark's reader)."""

from __future__ import annotations

import math

from wrra.envs.bench import run_world_benchmark


def test_world_benchmark_reports_ticks_behaviors_and_vector_envs():
    rows = run_world_benchmark(ticks=50, behaviors=8, repeats=1, vector_steps=4)
    cases = [r["case"] for r in rows]
    assert cases[0] == "bare space.step" and rows[0]["ratio"] == 1.0
    assert any("no sensors" in c for c in cases) and any("sensors at rates" in c for c in cases)
    behavior = next(r for r in rows if "behaviors_per_s" in r)
    assert behavior["outcomes"] == {"succeeded": sum(behavior["outcomes"].values())}
    assert behavior["ticks_per_behavior"] > 0
    assert cases[-1] == "AsyncVectorEnv, 2 workers"
    assert all(math.isfinite(r["ratio"]) and r["ratio"] > 0 for r in rows)
