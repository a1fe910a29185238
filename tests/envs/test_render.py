"""Rendering without a display, the ``wrra render`` command and the human window's
missing-extra error."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from wrra.cli import main
from wrra.envs.hlc import Controller
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.render import MissingExtraError, render_world
from wrra.envs.world import World


def small() -> HouseLayout:
    return HouseLayout(
        "small",
        (Room("a", "LivingRoom", Rect(0, 0, 4, 4)), Room("b", "Kitchen", Rect(4, 0, 8, 4))),
        (Door("d1", ("a", "b"), (4.0, 2.0), 0.9),),
        (HouseObject("sofa1", "Sofa", "a", (1.0, 3.3, 0.0), (1.6, 0.7)),),
        Start("a", (2.0, 2.0, 0.0)),
        "Kitchen",
    )


def _count(image: np.ndarray, rgb: tuple[int, int, int], tol: int = 40) -> int:
    return int((np.abs(image.astype(int) - rgb).sum(axis=2) < tol).sum())


def test_rgb_array_has_the_requested_width_and_the_house_aspect():
    image = World(small()).render(width=400)
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.shape[1] == 400
    assert 200 < image.shape[0] < 320  # an 8 x 4 m house, plus a title line


def test_image_shows_walls_objects_and_the_robot():
    world = World(small())
    robot = Controller(world)
    image = render_world(world, width=400)
    assert _count(image, (0x33, 0x33, 0x33), 10) > 500  # walls
    assert _count(image, (0xC9, 0xA6, 0x6B), 10) > 200  # the sofa
    assert _count(image, (0x2B, 0x6C, 0xB0), 10) > 50  # the robot
    # After driving, the robot's pixels have moved and a trajectory is drawn.
    robot.go_to_door("d1")
    moved = render_world(world, width=400)
    assert _count(moved, (0xE5, 0x3E, 0x3E), 60) > 10
    assert not np.array_equal(image, moved)


def test_render_command_writes_a_png(tmp_path):
    out = tmp_path / "house.png"
    assert main(["render", "--layout", "paper", "--out", str(out), "--width", "300"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".render-*"))


def test_render_command_reports_bad_input_in_one_line(tmp_path, capsys):
    assert main(["render", "--layout", "nowhere", "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wrra render: error: layout 'nowhere'") and "\n" not in err
    assert main(["render", "--layout", "paper", "--out", str(tmp_path / "no" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_human_mode_without_pygame_names_the_render_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)
    with pytest.raises(MissingExtraError, match=r"wrra\[render\]"):
        World(small()).render(mode="human")


def test_unknown_mode_is_an_error():
    with pytest.raises(ValueError, match="mode must be"):
        World(small()).render(mode="ascii")


def test_semantic_map_panel_lists_places_objects_and_connections():
    from wrra.envs.render import map_lines
    from wrra.perception.semantic_map import (
        Connection,
        DoorNode,
        ObjectNode,
        PlaceNode,
        SemanticMap,
    )

    m = SemanticMap(
        places=(
            PlaceNode("p1", "LivingRoom", (("Kitchen", 0.25), ("LivingRoom", 0.75)),
                      ("sofa1",), ("d1",), True, False),
            PlaceNode("p2", None, (), (), (), True, False),
        ),
        doors=(DoorNode("d1", True, ("p1", "p2")),),
        objects=(ObjectNode("sofa1", "Sofa", ("p1",)),),
        connections=(Connection("p1", "p2", "d1"),),
        current_place="p2",
    )  # fmt: skip
    assert map_lines(m) == [
        " p1: LivingRoom (P = 0.75)  [Sofa]",
        "*p2: unknown",
        "  p1 -d1- p2 (visited)",
    ]
