"""The behaviors use the world only through the public robot interface: no layout, no
true pose, no private attribute; the import graph has no cycle; a failed behavior
keeps what it saw."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import networkx as nx
import pytest
from houses import kitchen_house, two_doors

import wrra
from wrra.envs.hlc import Controller
from wrra.envs.layout import HouseObject
from wrra.envs.robot import Robot
from wrra.envs.world import World
from wrra.perception.detections import Outcome, Pose

#: The members of the robot interface (the Robot protocol), and nothing else.
INTERFACE = frozenset(
    name for name in dir(Robot) if not name.startswith("_") and name not in dir(object)
)


class Guarded:
    """A world seen through the robot interface only: anything else raises."""

    def __init__(self, world: World) -> None:
        object.__setattr__(self, "_world", world)

    def __getattr__(self, name: str):
        if name not in INTERFACE:
            raise AssertionError(f"a behavior read World.{name}, outside the robot interface")
        return getattr(object.__getattribute__(self, "_world"), name)


def test_the_interface_is_sensors_a_velocity_command_and_a_tick():
    assert {"odometer", "laser", "objects", "doors", "tick", "velocity"} <= INTERFACE
    assert not INTERFACE & {"layout", "pose", "geometry", "current_room", "space", "trajectory"}


def test_the_guard_catches_a_read_of_the_layout_or_the_true_pose():
    guarded = Guarded(World(two_doors()))
    for name in ("layout", "pose", "current_room", "_room", "geometry"):
        with pytest.raises(AssertionError, match=f"World.{name}"):
            getattr(guarded, name)


def test_behaviors_run_through_the_interface_alone():
    layout = kitchen_house()
    world = World(layout)
    robot = Controller(Guarded(world))
    results = [
        robot.explore(),
        robot.find_door(),
        robot.go_to_door("d1"),
        robot.pass_door("d1"),
        robot.explore(),
        robot.go_to_door("d2"),
        robot.pass_door("d2"),
    ]
    assert [r.outcome for r in results] == [Outcome.SUCCEEDED] * len(results)
    assert world.current_room() == "bedroom"


def test_the_behaviors_steer_by_the_pose_source_handed_in():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))
    calls = []

    def believed() -> Pose:
        calls.append(world.total_ticks)
        return world.odometer

    robot = Controller(world, believed)
    result = robot.go_to_door("d1")
    assert result.succeeded
    # Read once per tick, after the tick: never a stale pose.
    assert set(range(1, world.total_ticks + 1)) <= set(calls)


_SRC = Path(wrra.__file__).resolve().parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(_SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _load_time_imports(path: Path, name: str, known: set[str]) -> set[str]:
    """The wrra modules that ``path`` imports when it loads (its module-level imports)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            # ``from package import module`` depends on the module, not on the package's
            # __init__; any other name comes from ``base`` itself.
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in known else base)
    return {m for m in found if m == "wrra" or m.startswith("wrra.")}


def test_no_import_cycle_in_the_package():
    # What runs when a module loads forms no cycle. A function-level import that
    # delegates a convenience method (HouseLayout.save -> layout_json) is not a load-time
    # dependency, and neither is an import under ``if TYPE_CHECKING``.
    modules = {_module_name(p): p for p in _SRC.rglob("*.py")}
    graph = nx.DiGraph()
    for name, path in modules.items():
        for imported in _load_time_imports(path, name, set(modules)) & modules.keys():
            if imported != name:
                graph.add_edge(name, imported)
    assert graph.number_of_edges() > 100  # the walk found the package's imports
    assert list(nx.simple_cycles(graph)) == []


def test_a_failed_behavior_still_reports_the_doors_it_saw():
    world = World(two_doors(start=(2.0, 2.0, 0.0)))  # an empty room: nothing to see
    result = Controller(world).explore()
    assert result.outcome is Outcome.FAILED and result.failure == "nothing_seen"
    assert result.doors_seen == ("d1", "d2")


def test_the_costmap_holds_what_the_laser_saw_not_the_layout():
    table = HouseObject("table1", "Table", "a", (2.0, 1.0, 0.0), (0.8, 1.2))
    robot = Controller(World(two_doors([table], start=(0.8, 1.0, 0.0))))
    # Facing the table, the laser sees its west face; nothing is known behind the robot.
    pts = robot.place.points
    assert ((abs(pts[:, 0] - 1.6) < 0.06) & (abs(pts[:, 1] - 1.0) < 0.5)).sum() >= 3
    assert not (pts[:, 0] < 0.7).any()
    robot.explore()
    # After a full turn the west wall is there too, at its face (0.05 m from its centre).
    west = robot.place.points[:, 0]
    assert math.isclose(west.min(), 0.05, abs_tol=0.06)
