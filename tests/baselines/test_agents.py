"""The oracle and the fixed-policy agents in real houses."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from wrra.baselines.agents import OracleAgent, PolicyAgent, evaluate_agent, run_episodes
from wrra.envs.house_env import HouseEnv
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import PRESETS, load_preset
from wrra.navigation.paper_policy import PaperPolicy
from wrra.relational import Atom
from wrra.relational.policy import RandomPolicy


@pytest.mark.parametrize("preset", PRESETS)
def test_oracle_reaches_the_target_room_of_every_preset(preset):
    env = HouseEnv(layout=preset)
    (record,) = run_episodes(env, OracleAgent(), 1)
    assert record.success
    assert env.world.current_room() in {
        r.id for r in load_preset(preset).rooms_of_class(env.layout.target)
    }
    # It drives about the straight-line route (goals are reached within a tolerance,
    # so a little less is possible) and passes the route's doors.
    assert record.path_length >= 0.9 * oracle_route(env.layout).length
    passed = [b.args[0] for b in record.actions if b.predicate == "goToNextPlace"]
    assert len(passed) == len(oracle_route(env.layout).doors)


def test_oracle_in_the_paper_house_takes_the_case_study_route():
    env = HouseEnv(layout="paper")
    (record,) = run_episodes(env, OracleAgent(), 1)
    assert [str(b) for b in record.actions] == [
        "findDoor()",
        "goToDoor(d1)",
        "goToNextPlace(p2)",
        "exploration()",
    ]


def test_policy_agents_are_reproducible_and_evaluate_reports_spl():
    env = HouseEnv(layout="paper")
    a = evaluate_agent(env, PolicyAgent(PaperPolicy(), seed=3), 2, seed=5)
    b = evaluate_agent(env, PolicyAgent(PaperPolicy(), seed=3), 2, seed=5)
    assert a == b
    for row in a:
        assert 0.0 <= row["spl"] <= 1.0
        if row["success"]:
            expected = row["oracle_length"] / max(row["path_length"], row["oracle_length"])
            assert row["spl"] == pytest.approx(expected)
    rand = run_episodes(HouseEnv(layout="paper", max_behaviors=8), PolicyAgent(RandomPolicy()), 2)
    assert all(r.behaviors <= 8 for r in rand)


def test_oracle_path_length_is_the_oracles_driven_path():
    from wrra.baselines.agents import oracle_path_length

    layout = load_preset("corridor")
    (record,) = run_episodes(HouseEnv(layout=layout), OracleAgent(), 1, seed=11)
    assert oracle_path_length(layout) == pytest.approx(record.path_length)
    assert oracle_path_length(layout) >= 0.9 * oracle_route(layout).length


def test_evaluate_agent_names_each_episodes_house():
    env = HouseEnv(family="eval", houses=50)
    rows = evaluate_agent(env, PolicyAgent(PaperPolicy(), seed=0), 4, seed=0)
    names = [r["layout"] for r in rows]
    expected = []
    for i in range(4):
        env.reset(seed=i)
        expected.append(env.layout.name)
    assert names == expected and len(set(names)) > 1


@pytest.mark.parametrize("family", ["train", "eval"])
def test_oracle_solves_generated_houses(family):
    from wrra.envs.generator import generate_layout

    for house in range(10):
        layout = generate_layout(house, family=family)
        (record,) = run_episodes(HouseEnv(layout=layout), OracleAgent(), 1)
        assert record.success, f"{layout.name}: {[str(a) for a in record.actions]}"


def test_run_episodes_with_the_stall_guard_does_not_repeat_a_behavior_that_changed_nothing():
    sys.path.insert(0, str(Path(__file__).parents[1] / "relational"))
    from fake_env import stall_env

    explore, find = Atom("exploration"), Atom("findDoor")

    def keeps_exploring(env, situation, valid):
        return explore if explore in valid else valid[0]

    (plain,) = run_episodes(stall_env(max_steps=5), keeps_exploring, 1)
    assert plain.actions == (explore,) * 5 and plain.truncated
    (guarded,) = run_episodes(stall_env(max_steps=5), keeps_exploring, 1, stall_guard=True)
    assert guarded.actions == (explore, find) and guarded.success
