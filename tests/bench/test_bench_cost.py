"""A benchmark's cost per method and its projection to another protocol, by hand."""

from __future__ import annotations

from collections import Counter

import pytest
from _rows import run

from wrra.bench.cost import cost_by_method, cost_markdown, project_cost
from wrra.bench.protocol import RunTask, TransferProtocol, make_rounds
from wrra.bench.runner import TaskResult

SMALL = TransferProtocol(
    seeds=1, target_houses=1, source_episodes=10, target_episodes=4, sb3_steps=60
)


def result(method, phase, behaviors, cpu, ok=True):
    task = RunTask(method, 0, -1 if phase == "source" else 0, SMALL, "p", phase)
    rows = tuple(run(method, 0, [1] * len(behaviors), behaviors, phase=phase))
    if not ok:
        return TaskResult(task, (), "Boom: failed", cpu_time=cpu)
    return TaskResult(task, rows, wall_time=2 * cpu, cpu_time=cpu)


MEASURED = [
    result("random", "target", [25] * 4, 1.0),  # 25 steps per episode, 10 ms per step
    result("two-level-transfer", "source", [20] * 10, 2.0),  # 20 per episode, 10 ms
    # 50 steps in finished episodes, 10 more in the one the budget of 60 cut short
    result("dqn", "target", [10] * 5, 1.2),  # 20 ms per step
    result("dqn-transfer", "source", [40] * 5, 4.0),  # 20 ms per step
    result("random", "target", [99], 50.0, ok=False),  # failed: not counted
]


def test_cost_by_method_sums_steps_and_cpu_per_method_and_phase_sources_first():
    costs = cost_by_method(MEASURED)
    assert [(c.method, c.phase) for c in costs] == [
        ("two-level-transfer", "source"),
        ("dqn-transfer", "source"),
        ("random", "target"),
        ("dqn", "target"),
    ]
    random = costs[2]
    assert (random.runs, random.episodes, random.steps) == (1, 4, 100)
    assert random.cpu_seconds == pytest.approx(1.0) and random.wall_seconds == pytest.approx(2.0)
    assert random.cpu_ms_per_step == pytest.approx(10.0)
    assert random.steps_per_episode == pytest.approx(25.0)
    dqn = costs[3]
    assert dqn.steps == 60 and dqn.cpu_ms_per_step == pytest.approx(20.0)


def test_projection_scales_episodes_budgets_and_source_multiples():
    full = TransferProtocol(
        seeds=2,
        target_houses=3,
        source_episodes=30,
        target_episodes=10,
        sb3_steps=500,
        sb3_source_multiplier=2.0,
        methods=("random", "dqn", "dqn-transfer"),
    )
    p = project_cost(cost_by_method(MEASURED), full)
    by = {(r.method, r.phase): r for r in p.rows}
    # two-level SARSA's source runs set the SB3 source budget, so they run (and cost)
    # although two-level-transfer is not among the methods: 20 steps × 30 episodes
    source = by[("two-level-transfer", "source")]
    assert (source.runs, source.steps) == (2, 2 * 600)
    assert source.cpu_seconds == pytest.approx(2 * 600 * 0.010)
    sb3_source = by[("dqn-transfer", "source")]
    assert sb3_source.steps == 2 * 1200 and sb3_source.cpu_seconds == pytest.approx(48.0)
    # 2 seeds × 3 houses of 10 episodes at 25 steps; SB3 runs its budget exactly
    assert by[("random", "target")].steps == 6 * 250
    assert by[("dqn", "target")].steps == 6 * 500
    assert by[("dqn", "target")].cpu_seconds == pytest.approx(6 * 500 * 0.020)
    assert ("dqn-transfer", "target") not in by  # not measured: left out
    assert p.steps == 1200 + 2400 + 1500 + 3000
    assert p.wall_seconds(2) == pytest.approx(p.cpu_seconds / 2)
    text = cost_markdown(p.rows)
    assert "| dqn | target | 6 | 3,000 |" in text and "| all |" in text


def test_projected_runs_are_the_runs_the_protocol_makes(tmp_path):
    full = TransferProtocol(seeds=2, target_houses=3)
    measured = cost_by_method(
        [result(m, "target", [5], 1.0) for m in full.methods]
        + [result(m, "source", [5], 1.0) for m in full.methods if m.endswith("-transfer")]
    )
    projected = {(r.method, r.phase): r.runs for r in project_cost(measured, full).rows}
    tasks = make_rounds(full, tmp_path, 0)
    tasks += make_rounds(full, tmp_path, 1, source_steps={0: 5, 1: 5})
    tasks += make_rounds(full, tmp_path, 2)
    assert projected == dict(Counter((t.method, t.phase) for t in tasks))
