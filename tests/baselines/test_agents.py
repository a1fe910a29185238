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


class _Stand:
    """The parts of a HouseEnv the oracle reads, set by hand."""

    def __init__(self, layout, room):
        from types import SimpleNamespace

        self.unwrapped = self
        self.layout = layout
        self.last_result = None
        self.room = room
        self.world = SimpleNamespace(current_room=lambda: self.room, total_ticks=0, pose=None)
        self.enter(room)
        self.perception = SimpleNamespace(
            is_explored=lambda: True, door_to=lambda place: {"p1": "d0"}[place]
        )

    def enter(self, room):
        """Stand in the middle of ``room``."""
        from types import SimpleNamespace

        r = self.layout.room(room).rect
        self.room = room
        self.world.pose = SimpleNamespace(x=(r.x0 + r.x1) / 2, y=(r.y0 + r.y1) / 2, theta=0.0)


def test_oracle_crosses_a_target_room_it_cannot_recognise_before_exploring_it_again():
    from types import SimpleNamespace

    from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
    from wrra.navigation.vocabulary import EXPLORATION, FIND_DOOR
    from wrra.relational import Situation

    # a -d0- b -d1- c, the target class only in b.
    layout = HouseLayout(
        "cross",
        (
            Room("a", "LivingRoom", Rect(0, 0, 4, 4)),
            Room("b", "Kitchen", Rect(4, 0, 8, 4)),
            Room("c", "BedRoom", Rect(8, 0, 12, 4)),
        ),
        (Door("d0", ("a", "b"), (4.0, 2.0), 0.9), Door("d1", ("b", "c"), (8.0, 2.0), 0.9)),
        (HouseObject("o", "Refrigerator", "b", (6.0, 3.5, 0.0), (0.6, 0.6)),),
        Start("a", (2.0, 2.0, 0.0)),
        "Kitchen",
    )
    env = _Stand(layout, "a")
    agent = OracleAgent()
    through, go_d0, go_d1 = (
        Atom("goToNextPlace", ("p1",)),
        Atom("goToDoor", ("d0",)),
        Atom("goToDoor", ("d1",)),
    )
    valid = (EXPLORATION, FIND_DOOR, through, go_d0)
    situation = Situation()
    assert agent(env, situation, valid) == through
    env.enter("b")
    env.world.total_ticks = 100
    env.last_result = SimpleNamespace(failure=None)
    # Two explorations, then (the room still unrecognised) across it: not back
    # through the door it came in by while another is in view, and only then again.
    assert [agent(env, situation, valid) for _ in range(2)] == [EXPLORATION] * 2
    assert agent(env, situation, (EXPLORATION, FIND_DOOR)) == FIND_DOOR
    assert agent(env, situation, (EXPLORATION, FIND_DOOR, go_d0, go_d1)) == go_d1
    assert agent(env, situation, valid) == EXPLORATION
    assert agent(env, situation, valid) == EXPLORATION
    assert agent(env, situation, valid) == go_d0
