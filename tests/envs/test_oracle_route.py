"""The oracle's door graph and shortest route, against hand-computed lengths."""

from __future__ import annotations

import itertools
import math

import pytest

from wrra.envs.layout import HouseLayout
from wrra.envs.oracle import OracleRoute, door_graph, oracle_route
from wrra.envs.presets import load_preset
from wrra.errors import LayoutError


class StandInKB:
    rooms = ("BathRoom", "BedRoom", "DiningRoom", "Hallway", "Kitchen", "LivingRoom")
    objects = ("Oven", "Sofa")

    def resolve(self, obj):
        return obj

    def room_posterior(self, objects, prior="uniform"):
        kitchen = 0.9 if "Oven" in objects else 0.0
        rest = (1.0 - kitchen) / (len(self.rooms) - 1)
        return {r: kitchen if r == "Kitchen" else rest for r in self.rooms}


def three_rooms(start_xy=(1.0, 1.0)):
    """a (living) with a kitchen b to the east and a kitchen c to the north.

    ::

        +------+
        |  c   |
        +--d2--+------+
        |  a   d1  b  |
        +------+------+
    """
    return HouseLayout.from_json(
        {
            "name": "ell",
            "target": "Kitchen",
            "start": {"room": "a", "pose": [*start_xy, 0.0]},
            "rooms": [
                {"id": "a", "class": "LivingRoom", "rect": [0.0, 0.0, 4.0, 4.0]},
                {"id": "b", "class": "Kitchen", "rect": [4.0, 0.0, 8.0, 4.0]},
                {"id": "c", "class": "Kitchen", "rect": [0.0, 4.0, 4.0, 8.0]},
            ],
            "doors": [
                {"id": "d1", "rooms": ["a", "b"], "position": [4.0, 1.0], "width": 0.9},
                {"id": "d2", "rooms": ["c", "a"], "position": [2.0, 4.0], "width": 0.9},
            ],
            "objects": [  # far from the doors: a kitchen is recognised by its oven
                {
                    "id": "o1",
                    "class": "Oven",
                    "room": "b",
                    "pose": [7.5, 3.5, 0.0],
                    "footprint": [0.6, 0.6],
                },
                {
                    "id": "o2",
                    "class": "Oven",
                    "room": "c",
                    "pose": [3.5, 7.5, 0.0],
                    "footprint": [0.6, 0.6],
                },
            ],
        },
        kb=StandInKB(),
    )


def test_nearest_target_room_by_metric_length():
    # From (1, 1): to d1's front (3.3, 1) is 2.3 m, then 0.7 + 0.9 m through: 3.9 m.
    # Via d2: |(1, 1) - (2, 3.3)| = sqrt(6.29) = 2.508 m, + 1.6 m = 4.108 m.
    route = oracle_route(three_rooms((1.0, 1.0)))
    assert route.doors == ("d1",) and route.rooms == ("a", "b")
    assert route.length == pytest.approx(3.9)
    assert [c for p in route.waypoints for c in p] == pytest.approx([1.0, 1.0, 3.3, 1.0, 4.9, 1.0])
    # From (1, 2.5): via d1 sqrt(2.3^2 + 1.5^2) + 1.6 = 4.346; via d2 sqrt(1 + 0.64) + 1.6 = 2.881.
    route = oracle_route(three_rooms((1.0, 2.5)))
    assert route.doors == ("d2",) and route.rooms == ("a", "c")
    assert route.length == pytest.approx(math.sqrt(1.64) + 1.6)


def test_route_through_several_doors_in_the_loop_preset():
    loop = load_preset("loop")
    route = oracle_route(loop)
    # start (2.5, 2) -> d1 front (4.3, 2) -> (5.9, 2) -> d2 front (7.8, 1) -> (9.4, 1)
    # -> d3 front (10.25, 3.3) -> (10.25, 4.9): the other way round is 12.636 m.
    expected = 1.8 + 1.6 + math.hypot(1.9, 1.0) + 1.6 + math.hypot(0.85, 2.3) + 1.6
    assert route.doors == ("d1", "d2", "d3")
    assert route.rooms == ("living", "dining", "kitchen", "bedroom")
    assert route.length == pytest.approx(expected)
    legs = route.waypoints
    assert sum(math.dist(p, q) for p, q in itertools.pairwise(legs)) == pytest.approx(expected)


def test_other_targets_and_the_trivial_route():
    ell = three_rooms()
    living = oracle_route(ell, target="LivingRoom")
    assert living == OracleRoute((), ("a",), 0.0, ((1.0, 1.0),))
    with pytest.raises(LayoutError, match="no room of class 'BathRoom'"):
        oracle_route(ell, target="BathRoom")


def test_door_graph_has_one_edge_per_door_with_metric_weights():
    graph = door_graph(three_rooms())
    assert sorted(graph.nodes) == ["a", "b", "c"]
    assert graph.nodes["c"]["room_class"] == "Kitchen"
    assert graph.number_of_edges() == 2
    ab = graph.edges["a", "b"]
    assert ab["door"] == "d1"
    # centre (2, 2) -> door (4, 1) -> centre (6, 2): 2 * sqrt(5)
    assert ab["weight"] == pytest.approx(2 * math.sqrt(5.0))
    assert graph.edges["c", "a"]["weight"] == pytest.approx(4.0)


def test_the_oracle_agent_takes_the_next_best_route_after_two_failures(monkeypatch):
    from dataclasses import replace

    from wrra.baselines.agents import OracleAgent, run_episodes
    from wrra.envs.hlc import Controller
    from wrra.envs.house_env import HouseEnv
    from wrra.envs.layout import Door, HouseObject, Rect, Room, Start
    from wrra.perception.detections import Outcome

    # A valid house whose direct door d1 is made to fail: a valid layout is one the
    # robot can search, so the failure is injected into the behavior instead.
    layout = HouseLayout(
        "detour",
        (
            Room("living", "LivingRoom", Rect(0, 0, 4, 4)),
            Room("kitchen", "Kitchen", Rect(4, 0, 8, 4)),
            Room("hall", "Hallway", Rect(0, 4, 8, 6)),
        ),
        (
            Door("d1", ("living", "kitchen"), (4.0, 2.0), 0.9),
            Door("d2", ("living", "hall"), (1.0, 4.0), 0.9),
            Door("d3", ("hall", "kitchen"), (7.0, 4.0), 0.9),
        ),
        (
            HouseObject("sofa1", "Sofa", "living", (1.0, 0.5, 0.0), (1.4, 0.6)),
            HouseObject("stove1", "Stove", "kitchen", (7.5, 1.0, 0.0), (0.6, 0.6)),
            HouseObject("plant1", "PottedPlant", "hall", (4.0, 5.6, 0.0), (0.4, 0.4)),
        ),
        Start("living", (1.5, 2.0, 0.0)),
        "Kitchen",
    )
    assert oracle_route(layout).doors == ("d1",)
    assert oracle_route(layout, avoid=frozenset({"d1"})).doors == ("d2", "d3")
    real_go_to_door = Controller.go_to_door

    def blocked_d1(self, door_id):
        if door_id != "d1":
            return real_go_to_door(self, door_id)
        # A door the robot has not seen fails at once, without moving the robot.
        result = real_go_to_door(self, "unseen")
        return replace(result, outcome=Outcome.FAILED, failure="blocked")

    monkeypatch.setattr(Controller, "go_to_door", blocked_d1)
    (record,) = run_episodes(HouseEnv(layout=layout), OracleAgent(), 1)
    actions = [str(a) for a in record.actions]
    assert actions.count("goToDoor(d1)") == 2
    assert "goToDoor(d2)" in actions and "goToDoor(d3)" in actions
    assert record.success
