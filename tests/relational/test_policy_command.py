"""``wrra policy show``: a saved policy printed in the paper's notation, read back."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fake_env import house_env

from wrra.cli import main
from wrra.navigation import NAVIGATION
from wrra.relational import AbstractPolicy, SarsaConfig, TwoLevelSarsa
from wrra.relational.policy_text import parse_policy_text


@pytest.fixture
def saved(tmp_path: Path) -> Path:
    agent = TwoLevelSarsa(SarsaConfig(seed=0))
    agent.learn(house_env("c1", "c2", "p1"), 20, progress=False)
    agent.save(tmp_path / "policy.json", tmp_path / "q.json")
    return tmp_path / "policy.json"


def test_show_prints_the_policy_most_visited_first(
    saved: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["policy", "show", str(saved)]) == 0
    out = capsys.readouterr().out
    policy = AbstractPolicy.load(saved)
    back = parse_policy_text(out, vocabulary=NAVIGATION)
    assert back.table.keys() == policy.table.keys()
    for sigma, row in policy.table.items():
        assert back.table[sigma] == pytest.approx(row, rel=1e-5)
    visits = json.loads(saved.read_text(encoding="utf-8"))["metadata"]["visits"]
    shown = [line for line in out.splitlines() if line.startswith("# σ")]
    counts = [int(line.split("visited ")[1].split()[0]) for line in shown]
    assert counts == sorted(visits.values(), reverse=True)


def test_show_top(saved: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["policy", "show", str(saved), "--top", "1"]) == 0
    assert sum(line.startswith("# σ") for line in capsys.readouterr().out.splitlines()) == 1


@pytest.mark.parametrize(
    ("content", "problem"),
    [
        (None, "no such file"),
        (b"\xff", "not UTF-8"),
        (b'{"format": "wrra.abstract_policy", "version": 1, "policy": {}}', "no rows"),
    ],
)
def test_show_errors_are_one_line_with_rc_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes | None, problem: str
) -> None:
    path = tmp_path / "p.json"
    if content is not None:
        path.write_bytes(content)
    assert main(["policy", "show", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and problem in err and "Traceback" not in err
