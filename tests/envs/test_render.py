"""Rendering without a display, the ``wrra render`` command and the human window's
missing-extra error."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from wrra.cli import main
from wrra.envs.hlc import Controller
from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start
from wrra.envs.render import MAX_IMAGE_SIDE, MissingExtraError, render_world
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
    assert [p.name for p in tmp_path.iterdir()] == ["house.png"]  # no temporary file left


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


def tower() -> HouseLayout:
    # 4 m wide, 200 m tall: at 800 pixels wide the image would be 33,550 pixels high.
    return HouseLayout(
        "tower",
        (Room("a", "LivingRoom", Rect(0, 0, 4, 100)), Room("b", "Kitchen", Rect(0, 100, 4, 200))),
        (Door("d1", ("a", "b"), (2.0, 100.0), 0.9),),
        (
            HouseObject("sofa1", "Sofa", "a", (1.0, 3.3, 0.0), (1.6, 0.7)),
            HouseObject("oven1", "Oven", "b", (1.0, 199.0, 0.0), (0.6, 0.6)),
        ),
        Start("a", (2.0, 2.0, 0.0)),
        "Kitchen",
    )


@pytest.mark.parametrize("width", [63, MAX_IMAGE_SIDE + 1, 40000, 800.0, True])
def test_render_world_refuses_widths_out_of_bounds(width):
    with pytest.raises(ValueError, match=rf"width must be an integer in \[64, {MAX_IMAGE_SIDE}\]"):
        render_world(World(small()), width=width)


def test_render_world_refuses_an_image_taller_than_the_bound():
    with pytest.raises(ValueError, match=r"taller than wide.*more than 8192"):
        render_world(World(tower()), width=800)
    assert render_world(World(tower()), width=64).shape[0] <= MAX_IMAGE_SIDE


@pytest.mark.parametrize("width", ["40000", "63", "wide"])
def test_render_command_bounds_the_width_at_parse_time(tmp_path, capsys, width):
    out = tmp_path / "x.png"
    with pytest.raises(SystemExit) as info:
        main(["render", "--layout", "paper", "--out", str(out), "--width", width])
    assert info.value.code == 2
    assert "--width" in capsys.readouterr().err
    assert not out.exists()


def test_render_command_reports_a_too_tall_house_in_one_line(tmp_path, capsys):
    layout = tmp_path / "tower.json"
    tower().save(layout)
    assert main(["render", "--layout", str(layout), "--out", str(tmp_path / "t.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--width 800" in err and "taller than wide" in err
    assert not (tmp_path / "t.png").exists()


def test_render_command_refuses_a_folder_as_out(tmp_path, capsys):
    assert main(["render", "--layout", "paper", "--out", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_semantic_map_panel_is_bounded_in_height():
    from wrra.envs.render import MAX_PANEL_LINES, render_episode
    from wrra.perception.semantic_map import PlaceNode, SemanticMap

    def perception(places: int):
        nodes = tuple(PlaceNode(f"p{i}", None, (), (), (), True, False) for i in range(places))
        semantic_map = SemanticMap(
            places=nodes, doors=(), objects=(), connections=(), current_place="p0"
        )
        return type("P", (), {"situation": None, "semantic_map": semantic_map})()

    world = World(small())
    at_bound = render_episode(world, perception(MAX_PANEL_LINES), width=300)
    far_over = render_episode(world, perception(50 * MAX_PANEL_LINES), width=300)
    assert far_over.shape == at_bound.shape
