"""The wrra command as a user runs it: outputs, files and exit codes."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from wrra.bench.files import read_results_json
from wrra.cli import main
from wrra.envs.generator import generate_layout


def wrra(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "wrra.cli", *args], capture_output=True, text=True, check=False
    )


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("train")
    args = ["train", "--episodes", "6", "--seed", "1", "--out", str(out), "--no-progress"]
    assert main(args) == 0
    return out


def test_train_writes_policy_q_table_episodes_and_curve(trained: Path):
    policy = json.loads((trained / "policy.json").read_text(encoding="utf-8"))
    assert policy["format"] == "wrra.abstract_policy"
    for row in policy["policy"].values():
        assert abs(sum(row.values()) - 1.0) < 1e-9
    q = json.loads((trained / "q_abstract.json").read_text(encoding="utf-8"))
    assert q["format"] == "wrra.q_abstract"
    with open(trained / "episodes.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["episode"]) for r in rows] == list(range(6))
    assert (trained / "curve.png").read_bytes()[:4] == b"\x89PNG"


def test_evaluate_reports_success_behaviors_and_spl(trained: Path):
    proc = wrra(
        "evaluate", "--policy", str(trained / "policy.json"), "--layout", "paper", "--episodes", "2"
    )
    assert proc.returncode == 0, proc.stderr
    for measure in ("success", "behaviors", "path length", "spl"):
        assert f"| {measure} |" in proc.stdout


def test_evaluate_with_a_missing_policy_is_a_one_line_error(tmp_path: Path):
    proc = wrra("evaluate", "--policy", str(tmp_path / "none.json"))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


def test_train_with_an_unknown_layout_is_a_one_line_error(tmp_path: Path):
    proc = wrra("train", "--layout", "castle", "--episodes", "1", "--out", str(tmp_path))
    assert proc.returncode == 2
    assert "castle" in proc.stderr and "Traceback" not in proc.stderr


def test_transfer_command_compares_transfer_with_scratch_on_a_users_house(tmp_path: Path):
    house = replace(generate_layout(4, family="eval"), name="my-flat")
    path = house.save(tmp_path / "my-flat.json")
    out = tmp_path / "transfer"
    code = main(
        [
            "transfer",
            "--source-houses", "2",
            "--source-episodes", "3",
            "--target-layout", str(path),
            "--target-episodes", "2",
            "--max-behaviors", "12",
            "--world-preset", "ideal",
            "--seeds", "1",
            "--jobs", "1",
            "--backend", "serial",
            "--out", str(out),
            "--no-progress",
        ]
    )  # fmt: skip
    assert code == 0
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "| two-level-transfer |" in text and "| two-level-scratch |" in text
    assert (out / "curves.png").exists()
    settings, rows = read_results_json(out / "results.json")
    assert {r.house for r in rows if r.phase == "target"} == {"my-flat"}
    assert {r.method for r in rows} == {
        "two-level-scratch",
        "two-level-transfer",
        "two-level-zero-shot",
    }
    assert "| my-flat | two-level-zero-shot |" in text  # a user's house: its own row group
    assert settings["world_preset"] == "ideal"
    assert settings["target_layouts"] == [str(path)]


def test_bench_transfer_rejects_an_unknown_method(tmp_path: Path):
    proc = wrra("bench", "transfer", "--quick", "--methods", "a-star", "--out", str(tmp_path))
    assert proc.returncode == 2 and "a-star" in proc.stderr


# --------------------------------------------------------------- bad arguments, at once


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "--policy", "p.json", "--seed", "-1"],
        ["evaluate", "--policy", "p.json", "--episodes", "0"],
        ["evaluate", "--policy", "p.json", "--houses", "0"],
        ["case-study", "--seed", "-1"],
        ["case-study", "--seed", "one"],
        ["train", "--episodes", "1", "--out", "o", "--seed", "-1"],
        ["train", "--episodes", "0", "--out", "o"],
        ["train", "--episodes", "1", "--out", "o", "--max-behaviors", "-5"],
        ["kb", "query", "Sofa", "--lam", "x"],
    ],
)
def test_bad_numbers_are_refused_at_parse_time(argv, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "error: argument" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # nothing was started


def _no_work(*args, **kwargs):
    raise AssertionError("work started before the arguments were checked")


@pytest.mark.parametrize("where", ["file", "under-file"])
def test_train_checks_out_before_any_work(tmp_path, capsys, monkeypatch, where):
    import wrra.commands.train as train

    monkeypatch.setattr(train, "make_env", _no_work)
    blocker = tmp_path / "taken"
    blocker.write_text("not a folder", encoding="utf-8")
    out = blocker if where == "file" else blocker / "run"
    assert main(["train", "--episodes", "5", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"wrra train: error: --out {out}")
    assert blocker.read_text(encoding="utf-8") == "not a folder"


def test_train_with_houses_but_a_layout_is_refused(tmp_path, capsys):
    argv = [
        "train",
        "--layout",
        "paper",
        "--houses",
        "2",
        "--episodes",
        "1",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 2
    assert "--houses needs --family" in capsys.readouterr().err


def test_ctrl_c_during_train_saves_what_was_learned(tmp_path, capsys, monkeypatch):
    from wrra.relational.policy import AbstractPolicy, load_q_abstract
    from wrra.relational.sarsa import TwoLevelSarsa

    real = TwoLevelSarsa._episode
    calls = []

    def interrupted_third_episode(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(TwoLevelSarsa, "_episode", interrupted_third_episode)
    out = tmp_path / "run"
    argv = ["train", "--episodes", "50", "--seed", "2", "--out", str(out), "--no-progress"]
    assert main(argv) == 130
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1
    assert "interrupted after 2 of 50 episodes" in captured.err and str(out) in captured.err
    assert sorted(p.name for p in out.iterdir()) == [
        "episodes.csv",
        "policy.json",
        "q_abstract.json",
    ]
    with open(out / "episodes.csv", newline="", encoding="utf-8") as fh:
        assert [int(r["episode"]) for r in csv.DictReader(fh)] == [0, 1]
    assert len(AbstractPolicy.load(out / "policy.json")) > 0  # a usable, non-empty policy
    q = load_q_abstract(out / "q_abstract.json")
    assert q and all(isinstance(v, float) for row in q.values() for v in row.values())


def test_ctrl_c_in_the_first_episode_keeps_an_earlier_run(tmp_path, capsys, monkeypatch):
    from wrra.relational.sarsa import TwoLevelSarsa

    out = tmp_path / "run"
    out.mkdir()
    (out / "policy.json").write_text("earlier", encoding="utf-8")

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(TwoLevelSarsa, "_episode", interrupted)
    assert main(["train", "--episodes", "5", "--out", str(out), "--no-progress"]) == 130
    assert "nothing saved" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["policy.json"]
    assert (out / "policy.json").read_text(encoding="utf-8") == "earlier"


def test_ctrl_c_in_any_command_exits_130_in_one_line(capsys, monkeypatch):
    import wrra.commands.case_study as case_study

    def interrupted(**kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(case_study, "run_case_study", interrupted)
    assert main(["case-study"]) == 130
    assert capsys.readouterr().err == "wrra case-study: interrupted\n"


# --------------------------------------------------------------- case-study exit codes


def test_case_study_exit_code_when_the_target_is_reached(capsys):
    assert main(["case-study"]) == 0
    assert "Target room reached" in capsys.readouterr().out


def test_case_study_exit_code_when_the_episode_fails(capsys, monkeypatch):
    import functools

    import wrra.commands.case_study as case_study
    from wrra.envs.case_study import run_case_study

    # Two behaviors are too few to reach the kitchen: the episode ends unsuccessful.
    monkeypatch.setattr(
        case_study, "run_case_study", functools.partial(run_case_study, max_steps=2)
    )
    assert main(["case-study"]) == case_study.EXIT_NOT_REACHED == 3
    assert "Target room NOT reached" in capsys.readouterr().out


def test_case_study_crash_is_not_reported_as_a_failed_episode(monkeypatch):
    import wrra.commands.case_study as case_study

    def crash(**kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(case_study, "run_case_study", crash)
    # Not turned into an exit code: Python prints the traceback and exits with 1.
    with pytest.raises(RuntimeError, match="a bug"):
        main(["case-study"])


def test_case_study_exit_codes_are_documented():
    proc = wrra("case-study", "--help")
    assert "3 episode ended without reaching it" in " ".join(proc.stdout.split())


def test_case_study_checks_render_before_any_work(tmp_path, capsys, monkeypatch):
    import wrra.commands.case_study as case_study

    monkeypatch.setattr(case_study, "run_case_study", _no_work)
    blocker = tmp_path / "frames"
    blocker.write_text("", encoding="utf-8")
    assert main(["case-study", "--render", str(blocker)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--render {blocker}: is a file" in err


def test_command_modules_import_command_error_from_errors():
    import ast

    import wrra.commands

    folder = Path(wrra.commands.__file__).parent
    mine = ["_env_args", "case_study", "evaluate", "kb", "render", "train"]
    for name in mine:
        tree = ast.parse((folder / f"{name}.py").read_text(encoding="utf-8"))
        sources = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert "wrra.cli" not in sources, name


@pytest.mark.parametrize("family", ["stress", "large", "grid"])
def test_train_and_evaluate_take_every_family_and_a_noise_preset(family):
    import argparse

    from wrra.commands._env_args import add_env_arguments, make_env
    from wrra.envs.config import WorldConfig

    parser = argparse.ArgumentParser()
    add_env_arguments(parser, default_family=None)
    args = parser.parse_args(["--family", family, "--houses", "2", "--world-preset", "realistic"])
    env = make_env(args)
    assert env.family == family
    assert env.world_config == WorldConfig.preset("realistic")
    env.reset(seed=0)
    assert env.layout.name.startswith(f"{family}-")
    default = make_env(parser.parse_args(["--family", family]))
    assert default.world_config == WorldConfig.preset("ideal")


def test_an_unknown_noise_preset_is_refused_by_the_parser():
    proc = wrra("evaluate", "--policy", "p.json", "--world-preset", "foggy")
    assert proc.returncode == 2
    assert "--world-preset" in proc.stderr and "foggy" in proc.stderr


def test_a_reader_that_stops_early_gets_no_traceback():
    # ``wrra … | head``: the reader closes the pipe before the command prints.
    proc = subprocess.Popen(
        [sys.executable, "-m", "wrra.cli", "layout", "validate", "paper"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert b"Traceback" not in err and b"Exception ignored" not in err, err
    assert proc.returncode == 141
