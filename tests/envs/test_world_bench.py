"""The world benchmark runs end to end and reports every figure (timings are not
asserted: they are ratios for the benchmark's reader)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wrra.envs.bench import lockstep_ceiling, run_world_benchmark


def test_world_benchmark_reports_ticks_behaviors_and_vector_envs():
    rows = run_world_benchmark(ticks=50, behaviors=8, repeats=1, vector_steps=4)
    cases = [r["case"] for r in rows]
    assert cases[0] == "bare space.step" and rows[0]["ratio"] == 1.0
    assert cases[1].startswith("bare cpSpaceStep")
    assert any("no sensors" in c for c in cases) and any("sensors at rates" in c for c in cases)
    behavior = next(r for r in rows if "behaviors_per_s" in r)
    assert behavior["outcomes"] == {"succeeded": sum(behavior["outcomes"].values())}
    assert behavior["ticks_per_behavior"] > 0
    assert cases[-2] == "AsyncVectorEnv, 2 workers"
    assert 0.0 < rows[-2]["cpu_share"] <= 1.5
    assert cases[-1].startswith("AsyncVectorEnv, 2 workers: lockstep ceiling")
    assert 1.0 <= rows[-1]["ratio"] <= 2.0
    assert all(math.isfinite(r["ratio"]) and r["ratio"] > 0 for r in rows)


def testlockstep_ceiling_is_what_waiting_for_the_slower_worker_allows():
    # Equal steps: two workers double the rate; a vector step costs its longer env step.
    assert lockstep_ceiling(np.full(6, 0.01)) == pytest.approx(2.0)
    assert lockstep_ceiling(np.array([1.0, 3.0, 1.0, 3.0])) == pytest.approx(4.0 / 3.0)
    # An odd step out is left over, not paired with itself.
    assert lockstep_ceiling(np.array([1.0, 1.0, 9.0])) == pytest.approx(2.0)
