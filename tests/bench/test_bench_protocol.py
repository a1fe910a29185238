"""A tiny end-to-end transfer benchmark of every method: fairness, files and resuming."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import pytest
from _rows import run

from wrra.bench import protocol as protocol_module
from wrra.bench.files import read_results_json, read_rows
from wrra.bench.protocol import (
    BASELINE_OF,
    METHODS,
    SB3_METHODS,
    SB3_TRANSFER_METHODS,
    SB3_ZERO_SHOT_METHODS,
    SOURCE_OF,
    ZERO_SHOT_OF,
    RunTask,
    TransferProtocol,
    make_rounds,
    run_task,
)
from wrra.bench.runner import TaskResult, run_tasks
from wrra.bench.transfer import _Schedule, run_inputs, run_transfer_benchmark
from wrra.envs.config import WorldConfig
from wrra.envs.house_env import HouseEnv
from wrra.errors import ConfigError
from wrra.relational.config import SarsaConfig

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


def _runs(rows):
    runs = defaultdict(list)
    for r in rows:
        runs[(r.method, r.phase)].append(r)
    return runs


def test_every_method_runs_on_every_target(tiny_run: Path):
    rows = read_rows(tiny_run / "results.csv")
    assert {r.method for r in rows if r.phase == "target"} == set(METHODS)
    # Source runs: the transfer methods only, each pre-trained on the source houses.
    assert {r.method for r in rows if r.phase == "source"} == set(BASELINE_OF)
    runs = _runs(rows)
    for method in ("random", "oracle", "two-level-transfer"):
        assert len(runs[(method, "target")]) == TINY["target_episodes"]


def test_sb3_transfer_agents_get_the_same_source_budget_as_two_level_sarsa(tiny_run: Path):
    runs = _runs(read_rows(tiny_run / "results.json"))
    budget = sum(r.behaviors for r in runs[("two-level-transfer", "source")])
    for method in SB3_TRANSFER_METHODS:
        assert sum(r.behaviors for r in runs[(method, "source")]) == budget, method
        assert (tiny_run / "policies" / "seed-0" / f"{SB3_TRANSFER_METHODS[method]}.zip").exists()
    for method in [*SB3_METHODS, *SB3_TRANSFER_METHODS]:
        # N steps means N: no finished episode ends past the budget.
        assert runs[(method, "target")][-1].behavior_steps <= TINY["sb3_steps"], method


def test_results_files_summary_and_plots_are_written(tiny_run: Path):
    rows = read_rows(tiny_run / "results.csv")
    assert read_rows(tiny_run / "results.json") == rows
    per_run = [r for p in sorted((tiny_run / "runs").glob("*.json")) for r in read_rows(p)]
    assert sorted(per_run, key=repr) == sorted(rows, key=repr)
    text = (tiny_run / "summary.md").read_text(encoding="utf-8")
    for method in METHODS:
        assert f"| {method} |" in text
    for heading in ("## Goals", "## Cost", "target steps to 0.9", "total steps to 0.9"):
        assert heading in text
    # what each method cost, and what the full benchmark would cost at that rate
    assert "| dqn-transfer | source | 1 |" in text
    assert "Projected cost of the full benchmark, K = 1" in text
    assert "Projected cost of the full benchmark, K = 10" in text
    for name in ("curves.png", "curves_total.png"):
        assert (tiny_run / name).read_bytes()[:4] == b"\x89PNG"


def test_resume_reuses_every_finished_run(tiny_run: Path, tmp_path: Path):
    out = tmp_path / "again"
    out.mkdir()
    for p in (tiny_run / "runs").glob("*.json"):
        (out / "runs").mkdir(exist_ok=True)
        (out / "runs" / p.name).write_bytes(p.read_bytes())
    (out / "policies").symlink_to(tiny_run / "policies")
    # One run was lost: only it runs again.
    lost = out / "runs" / "target-random-seed0-house0.json"
    lost.unlink()
    protocol = TransferProtocol(**TINY)
    report = run_transfer_benchmark(protocol, out, backend="serial", progress=False, resume=True)
    assert not report.failed
    assert report.reused == len(list((tiny_run / "runs").glob("*.json"))) - 1
    assert lost.exists()

    # The same rows (a rerun only takes another wall time).
    def timeless(rows):
        return [replace(r, wall_time=0.0) for r in rows]

    assert timeless(read_rows(out / "results.csv")) == timeless(read_rows(tiny_run / "results.csv"))
    with pytest.raises(ConfigError, match=r"other settings .*target_episodes"):
        run_transfer_benchmark(
            replace(protocol, target_episodes=3), out, backend="serial", resume=True
        )


def test_reuse_from_another_folder_runs_only_what_the_new_setting_changes(
    tiny_run: Path, tmp_path: Path
):
    # K = 2 after K = 1: only the runs on SB3 source models depend on the multiplier.
    protocol = replace(TransferProtocol(**TINY), sb3_source_multiplier=2.0)
    out = tmp_path / "k2"
    donor = {p: p.read_bytes() for p in sorted(tiny_run.rglob("*")) if p.is_file()}
    report = run_transfer_benchmark(
        protocol, out, backend="serial", progress=False, reuse_from=tiny_run
    )
    assert not report.failed
    fresh = {
        p.name
        for p in (out / "runs").glob("*.json")
        if p.read_bytes() != (tiny_run / "runs" / p.name).read_bytes()
    }
    expected = {
        f"{phase}-{m}-seed0-house{house}.json"
        for m in SB3_TRANSFER_METHODS
        for phase, house in (("source", -1), ("target", 0))
    } | {f"target-{m}-seed0-house0.json" for m in SB3_ZERO_SHOT_METHODS}
    assert fresh == expected
    assert report.reused == len(list((tiny_run / "runs").glob("*.json"))) - len(expected)
    # The reused two-level source left its policy for a later resume in the new folder.
    assert (out / "policies" / "seed-0" / "policy.json").read_bytes() == (
        tiny_run / "policies" / "seed-0" / "policy.json"
    ).read_bytes()
    runs = _runs(read_rows(out / "results.csv"))
    budget = sum(r.behaviors for r in runs[("two-level-transfer", "source")])
    for method in SB3_TRANSFER_METHODS:
        assert sum(r.behaviors for r in runs[(method, "source")]) == 2 * budget, method
    # The donor folder is only read.
    assert {p: p.read_bytes() for p in sorted(tiny_run.rglob("*")) if p.is_file()} == donor
    with pytest.raises(ConfigError, match="no runs/ folder"):
        run_transfer_benchmark(protocol, tmp_path / "x", backend="serial", reuse_from=tmp_path)
    with pytest.raises(ConfigError, match="output folder"):
        run_transfer_benchmark(protocol, out, backend="serial", reuse_from=out)


def test_a_runs_inputs_are_what_it_reads():
    base = TransferProtocol(**TINY)
    other = replace(base, seeds=5, methods=("oracle",), sb3_source_multiplier=10.0)
    for method in ("oracle", "two-level-transfer", "two-level-zero-shot", "dqn"):
        task = RunTask(method, 0, 0, base, "p")
        assert run_inputs(task) == run_inputs(replace(task, protocol=other)), method
    # A run on an SB3 source model depends on that model's budget.
    for method in ("dqn-transfer", "maskable-ppo-zero-shot"):
        sb3 = RunTask(method, 0, 0, base, "p")
        assert run_inputs(sb3) != run_inputs(replace(sb3, protocol=other)), method
    task = RunTask("oracle", 0, 0, base, "p")
    assert run_inputs(task) != run_inputs(replace(task, protocol=replace(base, target_episodes=3)))


def test_a_runs_inputs_hold_the_learners_whole_configuration(monkeypatch):
    task = RunTask("two-level-transfer", 1, 0, TransferProtocol(**TINY), "p")
    config = run_inputs(task)["sarsa_config"]
    assert config == {k: v for k, v in SarsaConfig().to_dict().items() if k != "seed"}
    tuned = replace(task.protocol, sarsa=(("temperature", 0.3),))
    assert run_inputs(replace(task, protocol=tuned))["sarsa_config"]["temperature"] == 0.3
    # Runs saved under other learner defaults are other runs, even with no override.
    before = run_inputs(task)
    monkeypatch.setattr(
        protocol_module.SarsaConfig, "from_dict", classmethod(lambda cls, d: SarsaConfig(alpha=0.3))
    )
    assert run_inputs(task)["sarsa_config"]["alpha"] == 0.3
    assert run_inputs(task) != before


def test_per_run_files_hold_their_settings(tiny_run: Path):
    settings, rows = read_results_json(tiny_run / "runs" / "source-dqn-transfer-seed0-house-1.json")
    assert settings["run"] == "source-dqn-transfer-seed0-house-1"
    assert settings["budget"] == sum(r.behaviors for r in rows)
    assert settings["protocol"]["seeds"] == TINY["seeds"]


def test_a_failed_run_is_reported_and_the_others_are_written(tmp_path: Path):
    protocol = TransferProtocol(**{**TINY, "methods": ("random", "two-level-transfer")})
    broken = RunTask("two-level-transfer", 0, 0, protocol, str(tmp_path / "empty"))
    with pytest.raises(FileNotFoundError):
        run_task(broken)
    (random_task,) = [t for t in make_rounds(protocol, tmp_path, 0) if t.method == "random"]
    results = run_tasks(run_task, [broken, random_task], backend="serial", progress=False)
    assert results[0].error is not None and results[1].ok
    assert "two-level-transfer seed 0" in str(results[0].task)


def test_rounds_order_the_runs_by_what_they_need(tmp_path: Path):
    protocol = TransferProtocol(**{**TINY, "seeds": 2, "sb3_source_multiplier": 2.5})
    first = make_rounds(protocol, tmp_path, 0)
    assert {t.method for t in first if t.phase == "source"} == {"two-level-transfer"}
    assert not any(t.method in BASELINE_OF and t.phase == "target" for t in first)
    second = make_rounds(protocol, tmp_path, 1, source_steps={0: 10, 1: 7})
    budgets = {(t.method, t.seed): t.budget for t in second if t.phase == "source"}
    assert budgets[("dqn-transfer", 0)] == 25 and budgets[("ppo-transfer", 1)] == 18
    assert {t.method for t in second if t.phase == "target"} == {
        "two-level-transfer",
        "two-level-zero-shot",
    }
    third = make_rounds(protocol, tmp_path, 2)
    assert {t.method for t in third} == set(SB3_TRANSFER_METHODS) | set(SB3_ZERO_SHOT_METHODS)


def test_a_zero_shot_method_alone_gets_its_transfer_methods_source_run(tmp_path: Path):
    protocol = TransferProtocol(
        **{**TINY, "methods": ("maskable-ppo-zero-shot", "two-level-zero-shot")}
    )
    first = make_rounds(protocol, tmp_path, 0)
    assert [(t.method, t.phase) for t in first] == [("two-level-transfer", "source")]
    second = make_rounds(protocol, tmp_path, 1, source_steps={0: 10})
    assert {(t.method, t.phase) for t in second} == {
        ("maskable-ppo-transfer", "source"),
        ("two-level-zero-shot", "target"),
    }
    third = make_rounds(protocol, tmp_path, 2)
    assert {(t.method, t.phase) for t in third} == {("maskable-ppo-zero-shot", "target")}
    # Without a zero-shot or transfer method, no source run at all.
    fixed = TransferProtocol(**{**TINY, "methods": ("paper-policy",)})
    assert not any(t.phase == "source" for t in make_rounds(fixed, tmp_path, 0))


def test_zero_shot_runs_learn_nothing_on_the_target(tiny_run: Path):
    rows = read_rows(tiny_run / "results.csv")
    runs = _runs(rows)
    # No source rows of their own: they use their transfer method's source run.
    assert ("two-level-zero-shot", "source") not in runs
    assert ("maskable-ppo-zero-shot", "source") not in runs
    # Episode-budgeted like the fixed policies, not step-budgeted like SB3 learning.
    for method in ZERO_SHOT_OF:
        assert len(runs[(method, "target")]) == TINY["target_episodes"], method


def test_targets_from_families_or_layout_files():
    protocol = TransferProtocol(**{**TINY, "target_houses": 2})
    assert protocol.targets() == (("eval", 0), ("eval", 1))
    own = TransferProtocol(**{**TINY, "target_layouts": ("paper", "my.json")})
    assert own.targets() == ("paper", "my.json")


def test_protocol_rejects_unknown_methods_bad_counts_and_seen_targets():
    with pytest.raises(ConfigError, match="methods"):
        TransferProtocol(methods=("a-star",))
    with pytest.raises(ConfigError, match="seeds"):
        TransferProtocol(seeds=0)
    with pytest.raises(ConfigError, match="source family"):
        TransferProtocol(target_families=("train",))
    with pytest.raises(ConfigError, match="unknown layout family 'kitchen'"):
        TransferProtocol(target_families=("kitchen",))
    with pytest.raises(ConfigError, match="sb3_source_multiplier"):
        TransferProtocol(sb3_source_multiplier=0)
    with pytest.raises(ConfigError, match="world_preset: unknown preset 'noisy'"):
        TransferProtocol(world_preset="noisy")


def test_the_full_benchmark_runs_under_realistic_noise_the_quick_one_noise_free():
    assert TransferProtocol().world_preset == "realistic"
    assert TransferProtocol.quick().world_preset == "ideal"
    assert TransferProtocol.quick(world_preset="realistic").world_preset == "realistic"


def test_the_world_preset_reaches_every_env_of_a_run(tmp_path: Path, monkeypatch):
    seen: list[tuple[str, WorldConfig]] = []

    class RecordingEnv(HouseEnv):
        def reset(self, *, seed=None, options=None):
            result = super().reset(seed=seed, options=options)
            seen.append((self.layout.name, self.world_config))
            return result

    monkeypatch.setattr(protocol_module, "HouseEnv", RecordingEnv)
    protocol = TransferProtocol(
        **{**TINY, "methods": ("random", "two-level-transfer")}, world_preset="hard"
    )
    report = run_transfer_benchmark(protocol, tmp_path, backend="serial", progress=False)
    assert not report.failed
    houses = {name for name, _ in seen}
    # source houses (train family) and the target house (eval family) alike
    assert any(h.startswith("train-") for h in houses) and "eval-0" in houses
    assert {config for _, config in seen} == {WorldConfig.preset("hard")}
    settings, _ = read_results_json(tmp_path / "results.json")
    assert settings["world_preset"] == "hard"


def test_target_runs_of_a_failed_source_are_reported_not_run(tmp_path: Path):
    protocol = TransferProtocol(**{**TINY, "seeds": 2})
    schedule = _Schedule(protocol, tmp_path / "policies", tmp_path, False, None)
    ok_source, failed_source = make_rounds(protocol, tmp_path / "policies", 0)[:2]
    rows = tuple(run("two-level-transfer", 0, [True, False], [2, 3], phase="source"))
    released = schedule.follow_up(TaskResult(ok_source, rows))
    assert {(t.method, t.phase, t.budget) for t in released if t.phase == "source"} == {
        (m, "source", 5) for m in SB3_TRANSFER_METHODS
    }
    assert {(t.method, t.seed) for t in released if t.phase == "target"} == {
        ("two-level-transfer", 0),
        ("two-level-zero-shot", 0),
    }
    assert schedule.skipped == []
    assert schedule.follow_up(TaskResult(failed_source, (), "RuntimeError: boom")) == []
    # Every target run that waited on seed 1's source, through its SB3 source runs too.
    waiting = {m for m in protocol.methods if m in SOURCE_OF}
    assert {(r.task.method, r.task.seed) for r in schedule.skipped} == {(m, 1) for m in waiting}
    assert {r.error for r in schedule.skipped} == {"SourceFailed: no source run for seed 1"}


@pytest.mark.parametrize("method", ["paper-policy", "random", "oracle"])
def test_the_protocols_stall_guard_reaches_the_fixed_policies(monkeypatch, method):
    seen = []

    def fake_run_episodes(env, agent, episodes, reset_seeds=None, seed=0, stall_guard=False):
        seen.append(stall_guard)
        return []

    monkeypatch.setattr(protocol_module, "run_episodes", fake_run_episodes)
    for guard in (False, True):
        protocol = TransferProtocol(**{**TINY, "stall_guard": guard})
        protocol_module._target_rows(RunTask(method, 0, 0, protocol, "p"))
    assert seen == [False, method != "oracle"]  # the oracle follows its own route
    with pytest.raises(ConfigError, match="stall_guard"):
        TransferProtocol(**{**TINY, "stall_guard": "yes"})


def test_the_protocols_stall_guard_reaches_pi_ab_alone(monkeypatch):
    seen = []

    class FakeLearner:
        @classmethod
        def from_transfer(cls, config, *paths, vocabulary=None):
            seen.append(config.stall_guard)
            return cls()

        def evaluate(self, env, episodes, greedy=True, reset_seeds=None):
            return []

    monkeypatch.setattr(protocol_module, "TwoLevelSarsa", FakeLearner)
    for guard in (False, True):
        protocol = TransferProtocol(**{**TINY, "stall_guard": guard})
        protocol_module._target_rows(RunTask("two-level-zero-shot", 0, 0, protocol, "p"))
    assert seen == [False, True]


def test_a_target_house_gets_the_same_episodes_whatever_runs_beside_it(tmp_path):
    # Reset seeds follow a house's place in its own family (a file's name), not its
    # place among all the targets, so a per-family figure does not depend on which
    # other families or files ran with it.
    alone = TransferProtocol(**{**TINY, "target_families": ("grid",), "methods": ("paper-policy",)})
    beside = replace(alone, target_families=("eval", "grid"))
    assert beside.targets()[1] == alone.targets()[0] == ("grid", 0)

    def episodes(protocol, house):
        rows = run_task(RunTask("paper-policy", 0, house, protocol, str(tmp_path)))
        return [(r.house, r.success, r.behaviors, r.ticks) for r in rows]

    assert episodes(alone, 0) == episodes(beside, 1)
    files = ("paper", "loop")
    one = replace(alone, target_families=("eval",), target_layouts=files)
    other = replace(one, target_layouts=tuple(reversed(files)))
    assert episodes(one, 0) == episodes(other, 1)
