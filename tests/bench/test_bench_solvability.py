"""Every preset is solvable: following the oracle's doors with the behaviors reaches a
room of the target class."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from wrra.baselines.agents import OracleAgent
from wrra.bench.solvability import (
    HouseResult,
    SolvabilityReport,
    format_report,
    name_seed,
    run_layout_solvability,
    run_solvability,
)
from wrra.cli import main
from wrra.envs.generator import generate_layout
from wrra.envs.hlc import Controller
from wrra.envs.house_env import HouseEnv
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import PRESETS, load_preset
from wrra.envs.world import World
from wrra.errors import ConfigError


@pytest.mark.parametrize("name", PRESETS)
def test_preset_is_solved_by_the_oracle_route(name):
    layout = load_preset(name)
    route = oracle_route(layout)
    world = World(layout)
    robot = Controller(world)
    for door, room in zip(route.doors, route.rooms[:-1], strict=True):
        assert world.current_room() == room
        others = frozenset(d.id for d in layout.doors if room in d.rooms and d.id != door)
        # Look for this door (the behavior that makes it known), then go and pass.
        assert robot.find_door(ignore=others).succeeded, f"{name}: {door} not found"
        went = robot.go_to_door(door)
        assert went.succeeded, f"{name}: goToDoor({door}): {went.message}"
        passed = robot.pass_door(door)
        assert passed.succeeded, f"{name}: pass {door}: {passed.message}"
        assert passed.crossed_door == door
    assert world.current_room() == route.rooms[-1]
    assert layout.room(world.current_room()).room_class == layout.target


def test_generated_eval_houses_are_solved_by_the_oracle():
    report = run_solvability("eval", 3)
    assert report.counts("oracle") == {"solved": 3, "rejected": 0, "failed": 0}
    paper = report.counts("paper")
    assert sum(paper.values()) == 3 and paper["rejected"] == 0
    assert {r.name for r in report.results} == {"eval-0", "eval-1", "eval-2"}


def test_the_report_names_each_failure_and_rejection():
    report = SolvabilityReport(
        "stress",
        2,
        (
            HouseResult(0, "", "", "rejected", "doors[0].width: door 'd1' is too narrow"),
            HouseResult(1, "stress-1", "oracle", "failed", "truncated after 60 behaviors"),
            HouseResult(1, "stress-1", "paper", "solved", "", 9),
        ),
    )
    assert report.counts("oracle") == {"solved": 0, "rejected": 1, "failed": 1}
    assert report.counts("paper") == {"solved": 1, "rejected": 1, "failed": 0}
    text = format_report(report)
    assert "- house 0: doors[0].width: door 'd1' is too narrow" in text
    assert "- oracle, house 1 (stress-1): truncated after 60 behaviors" in text


def test_command_reports_counts_and_rejects_an_unknown_family(capsys):
    assert main(["bench", "solvability", "--family", "eval", "--houses", "2"]) == 0
    out = capsys.readouterr().out
    assert "| oracle | 2 | 0 | 0 |" in out
    assert main(["bench", "solvability", "--family", "nope", "--houses", "2"]) == 2
    assert "unknown family 'nope'" in capsys.readouterr().err


def _oracle_solves(layout, seed):
    env = HouseEnv(layout=layout, max_behaviors=60)
    agent = OracleAgent()
    situation, info = env.reset(seed=seed)
    done = False
    failures = []
    while not done:
        behavior = agent(env, situation, tuple(info["valid_behaviors"]))
        situation, _, terminated, truncated, info = env.step(behavior)
        if info.get("failure"):
            failures.append(f"{behavior}: {info['failure']}")
        done = terminated or truncated
    env.close()
    return info["success"], failures


def test_the_oracle_solves_thirty_stress_houses():
    unsolved = []
    for seed in range(30):
        layout = generate_layout(seed, family="stress")
        ok, failures = _oracle_solves(layout, seed)
        if not ok:
            unsolved.append((seed, failures[-3:]))
    assert not unsolved, unsolved


def test_a_rejected_draw_is_counted_with_its_faults(monkeypatch):
    import wrra.bench.solvability as solvability

    real = solvability.draw_layout

    def emptied(seed, family):  # house 1 with its target rooms emptied
        layout = real(seed, family=family)
        if seed != 1:
            return layout
        targets = {r.id for r in layout.rooms_of_class(layout.target)}
        return replace(layout, objects=tuple(o for o in layout.objects if o.room not in targets))

    monkeypatch.setattr(solvability, "draw_layout", emptied)
    monkeypatch.setattr(solvability, "AGENTS", ())  # no episodes: only the draws count
    report = run_solvability("stress", 2, start=0)
    (rejected,) = report.rejected
    assert rejected.house == 1 and rejected.status == "rejected"
    assert rejected.reason.startswith("target: no room of class")
    assert "holds no object" in rejected.reason
    assert report.counts("oracle") == {"solved": 0, "rejected": 1, "failed": 0}


def _narrow_door_file(tmp_path):
    """The paper house with door d1 narrower than the robot can pass."""
    from wrra.envs.dimensions import MIN_DOOR_WIDTH
    from wrra.envs.layout_json import layout_to_json

    paper = load_preset("paper")
    doors = tuple(replace(d, width=MIN_DOOR_WIDTH / 2) if d.id == "d1" else d for d in paper.doors)
    path = tmp_path / "narrow.json"
    path.write_text(json.dumps(layout_to_json(replace(paper, doors=doors))), encoding="utf-8")
    return path


def test_given_layouts_are_tried_or_rejected_with_their_faults(tmp_path):
    path = _narrow_door_file(tmp_path)
    report = run_layout_solvability(["paper", path])
    assert report.family == "" and report.houses == 2
    assert report.counts("oracle") == {"solved": 1, "rejected": 1, "failed": 0}
    (rejected,) = report.rejected
    assert rejected.house == 1 and rejected.name == str(path)
    assert "d1" in rejected.reason and "doors[" in rejected.reason
    assert {r.name for r in report.results if r.agent} == {"paper"}
    assert "Solvability of 2 given layouts, 'ideal' sensors" in format_report(report)


def test_the_world_preset_reaches_every_episode(monkeypatch):
    import wrra.bench.solvability as solvability

    seen = []

    class Recording(HouseEnv):
        def __init__(self, *args, world_config=None, **kwargs):
            seen.append(world_config)
            super().__init__(*args, world_config=world_config, **kwargs)

    monkeypatch.setattr(solvability, "HouseEnv", Recording)
    report = run_solvability("eval", 1, world_preset="realistic")
    assert seen == ["realistic"] and report.world_preset == "realistic"
    assert "'realistic' sensors" in format_report(report)
    with pytest.raises(ConfigError, match="world_preset: unknown preset 'foggy'"):
        run_layout_solvability(["paper"], world_preset="foggy")
    with pytest.raises(ConfigError, match="at least one layout"):
        run_layout_solvability([])


def test_command_takes_layout_files_and_refuses_a_missing_one(tmp_path, capsys):
    path = _narrow_door_file(tmp_path)
    assert main(["bench", "solvability", "--layout", "paper", str(path)]) == 0
    out = capsys.readouterr().out
    assert "| oracle | 1 | 1 | 0 |" in out and f"- house 1: {path}: doors[" in out
    missing = tmp_path / "missing.json"
    assert main(["bench", "solvability", "--layout", "paper", str(missing)]) == 2
    assert f"nor a file: {missing}" in capsys.readouterr().err
    assert main(["bench", "solvability", "--layout", "paper", "--houses", "3"]) == 2
    assert "--houses goes with --family" in capsys.readouterr().err


def test_the_oracle_solves_every_hand_made_benchmark_house():
    # Houses written by hand in shapes the generator does not draw: a table filling a
    # room, shelves hiding a hallway's far door, 1 m corridors, doors at corners, ...
    houses = sorted((Path(__file__).parents[2] / "benchmarks" / "houses").glob("*.json"))
    assert len(houses) >= 10
    report = run_layout_solvability(houses)
    assert report.counts("oracle") == {"solved": len(houses), "rejected": 0, "failed": 0}, [
        (r.name, r.reason) for r in report.results if r.status != "solved"
    ]


def test_a_house_gets_the_same_episodes_whatever_else_is_tried(monkeypatch):
    import wrra.bench.solvability as solvability

    seeds = []
    real = solvability._episode

    def recording(env, agent, seed):
        seeds.append(seed)
        return real(env, agent, seed)

    monkeypatch.setattr(solvability, "_episode", recording)
    first = run_layout_solvability(["paper", "loop"])
    alone, seeds[:] = list(seeds), []
    again = run_layout_solvability(["loop", "corridor", "paper"])
    # Two agents a house: paper's episodes come first in one run and last in the other.
    assert alone[:2] == seeds[4:] == [solvability.name_seed("paper")] * 2
    assert alone[2:] == seeds[:2] == [solvability.name_seed("loop")] * 2

    def outcomes(report, name):
        return [(r.agent, r.status, r.behaviors) for r in report.results if r.name == name]

    assert outcomes(first, "paper") == outcomes(again, "paper")
    assert outcomes(first, "loop") == outcomes(again, "loop")


def test_several_episodes_a_house_take_consecutive_seeds_and_count_each(capsys):
    report = run_layout_solvability(["paper"], episodes=3)
    base = name_seed("paper")
    assert [r.seed for r in report.results if r.agent == "oracle"] == [base, base + 1, base + 2]
    assert report.counts("oracle") == {"solved": 3, "rejected": 0, "failed": 0}
    assert "3 episodes per agent and house" in format_report(report)
    with pytest.raises(ConfigError, match="episodes: expected a whole number >= 1, got 0"):
        run_solvability("eval", 1, episodes=0)
    assert (
        main(["bench", "solvability", "--family", "eval", "--houses", "1", "--episodes", "2"]) == 0
    )
    assert "| oracle | 2 | 0 | 0 |" in capsys.readouterr().out


def test_the_paper_policy_leaves_an_empty_room_and_recognises_a_weak_target():
    # emptyroom: a room with no object, whose exploration ends facing away from its
    # other door; weakclue: a dead-end target room whose one object (a chair) leaves
    # the room uncertain until it has been explored.
    houses = [
        Path(__file__).parents[2] / "benchmarks" / "houses" / f"{n}.json"
        for n in ("emptyroom", "weakclue")
    ]
    report = run_layout_solvability(houses, world_preset="realistic", episodes=2)
    assert report.counts("paper") == {"solved": 4, "rejected": 0, "failed": 0}, [
        (r.name, r.reason) for r in report.failures
    ]
    assert max(r.behaviors for r in report.results if r.agent == "paper") <= 15


def test_the_oracle_solves_houses_made_by_recursive_subdivision():
    # benchmarks/subdivided_houses.py draws houses in a shape the generator does not
    # (a rectangle split recursively, doors anywhere along shared walls).
    import importlib.util

    from wrra.errors import LayoutError
    from wrra.kb import OmicsKB

    script = Path(__file__).parents[2] / "benchmarks" / "subdivided_houses.py"
    spec = importlib.util.spec_from_file_location("subdivided_houses", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    kb = OmicsKB.load()
    houses = []
    for seed in range(12):
        try:
            houses.append(module.subdivided_house(seed, kb))
        except LayoutError as exc:  # a draw validation refuses says where
            assert exc.faults and all(":" in f for f in exc.faults)
    assert len(houses) >= 6
    assert module.subdivided_house(3, kb) == houses[[h.name for h in houses].index("subdivided3")]
    report = run_layout_solvability(houses)
    assert report.counts("oracle")["failed"] == 0, [(r.name, r.reason) for r in report.failures]
