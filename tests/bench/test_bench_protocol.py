"""A tiny end-to-end transfer benchmark of every method; its files and rows."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from wrra.bench.protocol import METHODS, RunTask, TransferProtocol, make_tasks, run_task
from wrra.bench.results import COLUMNS, read_rows
from wrra.bench.transfer import run_transfer_benchmark
from wrra.errors import ConfigError

TINY = dict(
    source_houses=2,
    source_episodes=3,
    target_houses=1,
    target_episodes=2,
    sb3_steps=40,
    seeds=1,
    max_behaviors=12,
    window=2,
)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bench")
    report = run_transfer_benchmark(
        TransferProtocol(**TINY), out, jobs=1, backend="serial", progress=False
    )
    assert not report.failed, [r.describe() for r in report.failed]
    return out


def test_every_method_writes_well_formed_rows(tiny_run: Path):
    rows = read_rows(tiny_run / "results.csv")
    assert {r.method for r in rows} == set(METHODS)
    with open(tiny_run / "results.csv", newline="", encoding="utf-8") as fh:
        assert tuple(next(csv.reader(fh))) == COLUMNS
    for r in rows:
        assert r.behaviors >= 1 and r.ticks >= 0 and r.path_length >= 0.0
        assert 0.0 <= r.spl <= 1.0
        assert r.spl == 0.0 or r.success
        assert r.phase in ("source", "target")
    # Source rows belong to the transfer method only.
    assert {r.method for r in rows if r.phase == "source"} == {"two-level-transfer"}
    json_rows = json.loads((tiny_run / "results.json").read_text(encoding="utf-8"))
    assert len(json_rows["rows"]) == len(rows)


def test_behavior_steps_accumulate_within_each_run(tiny_run: Path):
    rows = read_rows(tiny_run / "results.json")
    runs: dict = {}
    for r in rows:
        runs.setdefault((r.method, r.seed, r.house, r.phase), []).append(r)
    for key, rs in runs.items():
        rs.sort(key=lambda r: r.episode)
        if key[0] in ("dqn", "ppo", "maskable-ppo"):
            # SB3 counts steps over its whole learn() call; they only grow.
            steps = [r.behavior_steps for r in rs]
            assert steps == sorted(steps)
            continue
        total = 0
        for r in rs:
            total += r.behaviors
            assert r.behavior_steps == total


def test_summary_and_plot_are_written(tiny_run: Path):
    text = (tiny_run / "summary.md").read_text(encoding="utf-8")
    for method in METHODS:
        assert f"| {method} |" in text
    assert "## Cost" in text
    assert (tiny_run / "curves.png").read_bytes()[:4] == b"\x89PNG"
    assert (tiny_run / "policies" / "seed-0" / "policy.json").exists()


def test_a_failed_run_is_reported_and_the_others_are_written(tmp_path: Path):
    protocol = TransferProtocol(**{**TINY, "methods": ("random", "two-level-transfer")})
    # The transfer run needs its source policy: remove it between the two rounds by
    # pointing the target runs at an empty folder.
    first, second = make_tasks(protocol, tmp_path / "nowhere")
    assert all(t.phase == "source" or t.method != "two-level-transfer" for t in first)
    broken = RunTask("two-level-transfer", 0, 0, protocol, str(tmp_path / "empty"))
    with pytest.raises(FileNotFoundError):
        run_task(broken)
    from wrra.bench.runner import run_tasks

    results = run_tasks(run_task, [broken, first[-1]], backend="serial", progress=False)
    assert results[0].error is not None and results[1].ok
    assert "two-level-transfer seed 0" in str(results[0].task)


def test_protocol_rejects_unknown_methods_and_bad_counts():
    with pytest.raises(ConfigError, match="methods"):
        TransferProtocol(methods=("a-star",))
    with pytest.raises(ConfigError, match="seeds"):
        TransferProtocol(seeds=0)
    with pytest.raises(ConfigError, match="target_layout"):
        TransferProtocol(target_layout="paper", target_houses=3)
