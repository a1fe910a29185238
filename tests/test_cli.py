"""The wrra command as a user runs it: outputs, files and exit codes."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from wrra.cli import main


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


def test_transfer_command_compares_transfer_with_scratch(tmp_path: Path):
    out = tmp_path / "transfer"
    code = main(
        [
            "transfer",
            "--source-houses", "2",
            "--source-episodes", "3",
            "--target-houses", "1",
            "--target-episodes", "2",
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


def test_bench_transfer_rejects_an_unknown_method(tmp_path: Path):
    proc = wrra("bench", "transfer", "--quick", "--methods", "a-star", "--out", str(tmp_path))
    assert proc.returncode == 2 and "a-star" in proc.stderr
