"""The shipped presets, and the paper's case study checked with plain geometry.

The geometry here (walls with door gaps, camera cones, occlusion) is written from the
agreed world defaults, independently of the world's sensor code: object cameras look
at heading offsets of +-0.35 rad with a 70 degree field of view and 6 m range,
occluded by walls and objects; the door camera looks straight ahead with a 90 degree
field of view and 8 m range, and reports only doors of the robot's room. Where a
check says something is NOT seen, occlusion by objects is ignored and every sample
point of an object or door gap counts, so the check holds for any reasonable sensor.
"""

from __future__ import annotations

import itertools
import math

import pytest

from wrra._data import data_dir
from wrra.envs.layout import HouseLayout
from wrra.envs.oracle import oracle_route
from wrra.envs.presets import PRESETS, load_layout, load_preset, preset_path
from wrra.errors import LayoutError

OBJECT_CAMERAS = (0.35, -0.35)
OBJECT_HALF_FOV = math.radians(35.0)
OBJECT_RANGE = 6.0
DOOR_HALF_FOV = math.radians(45.0)
DOOR_RANGE = 8.0


# -- independent geometry ---------------------------------------------------------


def walls(layout):
    """Every room edge as segments, with the door gaps on it cut out."""
    out = []
    for r in layout.rooms:
        q = r.rect
        edges = [
            ("y", q.y0, q.x0, q.x1),
            ("y", q.y1, q.x0, q.x1),
            ("x", q.x0, q.y0, q.y1),
            ("x", q.x1, q.y0, q.y1),
        ]
        for axis, c, lo, hi in edges:
            gaps = []
            for d in layout.doors:
                across, along = (d.position[0], d.position[1]) if axis == "x" else d.position[::-1]
                if abs(across - c) < 1e-9 and lo < along < hi:
                    gaps.append((along - d.width / 2, along + d.width / 2))
            cur = lo
            for g0, g1 in sorted(gaps):
                out.append((axis, c, cur, g0))
                cur = g1
            out.append((axis, c, cur, hi))
    return [((c, a), (c, b)) if axis == "x" else ((a, c), (b, c)) for axis, c, a, b in out]


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_cross(p, q, a, b):
    """True when segment p-q passes through segment a-b (touching p or q does not count)."""
    d1, d2 = cross(a, b, p), cross(a, b, q)
    d3, d4 = cross(p, q, a), cross(p, q, b)
    eps = 1e-12
    straddles = (d1 > eps and d2 < -eps) or (d1 < -eps and d2 > eps)
    return straddles and (
        (d3 > eps and d4 < -eps) or (d3 < -eps and d4 > eps) or min(abs(d3), abs(d4)) <= eps
    )


def corners(obj):
    x, y, th = obj.pose
    w, d = obj.footprint
    c, s = math.cos(th), math.sin(th)
    return [
        (x + c * u - s * v, y + s * u + c * v)
        for u, v in ((-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2))
    ]


def samples(obj, n=7):
    x, y, th = obj.pose
    w, d = obj.footprint
    c, s = math.cos(th), math.sin(th)
    pts = []
    for i in range(n):
        for j in range(n):
            u, v = w * (i / (n - 1) - 0.5), d * (j / (n - 1) - 0.5)
            pts.append((x + c * u - s * v, y + s * u + c * v))
    return pts


def angle_to(pose, point):
    a = math.atan2(point[1] - pose[1], point[0] - pose[0]) - pose[2]
    return (a + math.pi) % (2 * math.pi) - math.pi


def line_of_sight(layout, wall_list, origin, point, blockers=()):
    if any(segments_cross(origin, point, a, b) for a, b in wall_list):
        return False
    for other in blockers:
        cs = corners(other)
        if any(segments_cross(origin, point, cs[i], cs[(i + 1) % 4]) for i in range(4)):
            return False
    return True


def seen_objects(layout, pose, strict):
    """Ids of objects an object camera sees. ``strict``: other objects occlude and a
    sample must be clearly inside a cone; otherwise anything possibly seen counts."""
    wall_list = walls(layout)
    margin = -1e-3 if strict else 1e-3
    out = set()
    for obj in layout.objects:
        blockers = [o for o in layout.objects if o.id != obj.id] if strict else ()
        for pt in samples(obj):
            if math.dist(pose[:2], pt) > OBJECT_RANGE:
                continue
            bearing = angle_to(pose, pt)
            if not any(abs(bearing - off) <= OBJECT_HALF_FOV + margin for off in OBJECT_CAMERAS):
                continue
            if line_of_sight(layout, wall_list, pose[:2], pt, blockers):
                out.add(obj.id)
                break
    return out


def seen_doors(layout, pose, room_id, centre_only=False):
    """Ids of the room's doors whose centre (or any point of the gap) is in view."""
    out = set()
    for d in layout.doors:
        if room_id not in d.rooms:
            continue
        vertical = any(
            abs(d.position[0] - x) < 1e-9
            for r in layout.rooms
            if r.id in d.rooms
            for x in (r.rect.x0, r.rect.x1)
        ) and not any(
            abs(d.position[1] - y) < 1e-9
            for r in layout.rooms
            if r.id in d.rooms
            for y in (r.rect.y0, r.rect.y1)
        )
        ts = [0.0] if centre_only else [k / 10 - 0.5 for k in range(1, 10)]
        for t in ts:
            off = t * d.width
            pt = (
                (d.position[0], d.position[1] + off)
                if vertical
                else (d.position[0] + off, d.position[1])
            )
            if (
                math.dist(pose[:2], pt) <= DOOR_RANGE
                and abs(angle_to(pose, pt)) <= DOOR_HALF_FOV + 1e-3
            ):
                out.add(d.id)
                break
    return out


def normal_into(layout, door, room_id):
    """Unit normal of the door's wall into ``room_id``, from the rooms' centres."""
    here = layout.room(room_id).rect
    other = layout.room(door.rooms[0] if door.rooms[1] == room_id else door.rooms[1]).rect
    cx, cy = (here.x0 + here.x1) / 2, (here.y0 + here.y1) / 2
    if abs(here.x0 - other.x1) < 1e-9 or abs(here.x1 - other.x0) < 1e-9:
        return (1.0, 0.0) if cx > door.position[0] else (-1.0, 0.0)
    return (0.0, 1.0) if cy > door.position[1] else (0.0, -1.0)


def point_poly_distance(p, poly):
    inside = all(cross(poly[i], poly[(i + 1) % 4], p) >= 0 for i in range(4))
    if inside:
        return 0.0
    best = math.inf
    for i in range(4):
        a, b = poly[i], poly[(i + 1) % 4]
        dx, dy = b[0] - a[0], b[1] - a[1]
        t = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.dist(p, (a[0] + t * dx, a[1] + t * dy)))
    return best


# -- the presets -------------------------------------------------------------------


def test_presets_are_the_shipped_files():
    files = sorted(p.stem for p in (data_dir() / "layouts").glob("*.json"))
    assert list(PRESETS) == files == sorted(PRESETS)
    assert len(PRESETS) >= 4 and "paper" in PRESETS


@pytest.mark.parametrize("name", PRESETS)
def test_preset_loads_validates_and_is_solvable(name):
    layout = load_preset(name)
    assert layout.name == name
    assert layout.validate() is layout
    assert HouseLayout.from_json(layout.to_json()) == layout
    route = oracle_route(layout)
    assert route.rooms[0] == layout.start.room
    assert layout.room(route.rooms[-1]).room_class == layout.target
    assert len(route.doors) >= 1


@pytest.mark.parametrize("name", PRESETS)
def test_preset_leaves_room_to_drive_and_turn(name):
    layout = load_preset(name)
    for obj in layout.objects:
        poly = corners(obj)
        for d in layout.doors:
            assert point_poly_distance(d.position, poly) >= 1.2 - 1e-6, (obj.id, d.id)
        centre = layout.room(obj.room).rect.center
        assert point_poly_distance(centre, poly) >= 0.5, (obj.id, "room centre")
    # The oracle's straight legs keep a 0.25 m robot clear of every object.
    route = oracle_route(layout)
    pts = route.waypoints
    for p, q in itertools.pairwise(pts):
        for obj in layout.objects:
            cs = corners(obj)
            for k in range(21):
                t = k / 20
                x = (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))
                assert point_poly_distance(x, cs) >= 0.25, (name, obj.id, p, q)


def test_presets_differ_in_shape():
    shapes = {name: load_preset(name) for name in PRESETS}
    assert not shapes["apartment"].rooms_of_class("Hallway")
    assert 4 <= len(shapes["apartment"].rooms) <= 5
    corridor = shapes["corridor"]
    (hall,) = corridor.rooms_of_class("Hallway")
    assert hall.rect.width >= 3 * hall.rect.height
    assert sum(r.rect.y0 >= hall.rect.y1 for r in corridor.rooms) >= 3  # rooms above
    assert sum(r.rect.y1 <= hall.rect.y0 for r in corridor.rooms) >= 3  # and below
    loop = shapes["loop"]
    assert len(loop.doors) >= len(loop.rooms)  # a tree has one door fewer than rooms
    assert len({(s.start.room, s.target) for s in shapes.values()}) == len(shapes)


def test_load_layout_accepts_names_paths_and_values(tmp_path):
    paper = load_layout("paper")
    assert load_layout(paper) is paper
    assert load_layout(preset_path("paper")) == paper
    assert load_layout(str(preset_path("loop"))) == load_preset("loop")
    with pytest.raises(LayoutError, match="'no-such-house'"):
        load_layout("no-such-house")
    with pytest.raises(LayoutError, match="unknown preset 'nope'"):
        load_preset("nope")
    with pytest.raises(LayoutError, match="got int"):
        load_layout(42)


# -- the paper's house ---------------------------------------------------------------


@pytest.fixture(scope="module")
def paper():
    return load_preset("paper")


def test_paper_house_contents(paper):
    classes = sorted(r.room_class for r in paper.rooms)
    assert classes == [
        "BathRoom",
        "BedRoom",
        "BedRoom",
        "BedRoom",
        "DiningRoom",
        "Hallway",
        "Kitchen",
        "LivingRoom",
    ]

    def contents(room):
        return sorted(o.object_class for o in paper.objects if o.room == room.id)

    (hall,) = paper.rooms_of_class("Hallway")
    assert set(contents(hall)) == {"PottedPlant"} and len(contents(hall)) >= 2
    assert contents(paper.rooms_of_class("Kitchen")[0]) == ["Dishwasher", "Freezer", "Oven"]
    assert contents(paper.rooms_of_class("LivingRoom")[0]) == ["Armchair", "Armchair", "Sofa"]
    assert contents(paper.rooms_of_class("BathRoom")[0]) == ["Sink", "Toilet"]
    for bedroom in paper.rooms_of_class("BedRoom"):
        assert contents(bedroom) == ["Bed", "BedsideTable"]
    assert contents(paper.rooms_of_class("DiningRoom")[0]) == ["Chair"] * 6 + ["Table"]
    assert paper.room(paper.start.room).room_class == "LivingRoom"
    assert paper.target == "Kitchen"


def test_case_study_1_start_sees_sofa_and_armchair_and_no_door(paper):
    pose = paper.start.pose
    strict = seen_objects(paper, pose, strict=True)
    loose = seen_objects(paper, pose, strict=False)
    assert strict == loose
    assert sorted(paper.object(i).object_class for i in strict) == ["Armchair", "Sofa"]
    assert seen_doors(paper, pose, paper.start.room) == set()


def test_case_study_2_turning_ccw_first_door_is_d1(paper):
    x, y, th = paper.start.pose
    assert set(paper.door("d1").rooms) == {paper.start.room, paper.rooms_of_class("Kitchen")[0].id}
    for centre_only in (False, True):
        first = None
        for k in range(0, 721):
            seen = seen_doors(
                paper, (x, y, th + math.radians(k / 2)), paper.start.room, centre_only
            )
            if seen:
                first = seen
                break
        assert first == {"d1"}, centre_only


def test_case_study_3_at_d1_front_only_d1_is_seen(paper):
    d1 = paper.door("d1")
    nx, ny = normal_into(paper, d1, "living")
    front = (d1.position[0] + 0.7 * nx, d1.position[1] + 0.7 * ny)
    assert paper.door_front("d1", "living") == pytest.approx(front)
    pose = (*front, math.atan2(d1.position[1] - front[1], d1.position[0] - front[0]))
    assert seen_doors(paper, pose, "living") == {"d1"}
    # Standing there, no kitchen object shows through the gap.
    kitchen = {o.id for o in paper.objects if o.room == "kitchen"}
    assert not seen_objects(paper, pose, strict=False) & kitchen


def test_case_study_4_inside_the_kitchen_no_object_in_view(paper):
    d1 = paper.door("d1")
    nx, ny = normal_into(paper, d1, "kitchen")
    pose = (d1.position[0] + 0.9 * nx, d1.position[1] + 0.9 * ny, math.atan2(ny, nx))
    assert paper.room_at(*pose[:2]).room_class == "Kitchen"
    assert seen_objects(paper, pose, strict=False) == set()


def test_kitchen_objects_hidden_from_the_living_room(paper):
    """Along the case study's path in the living room (the start, the straight drive to
    d1's front, the front) and at the room's centre, looking any way, no kitchen
    object shows through d1's gap."""
    wall_list = walls(paper)
    kitchen = [o for o in paper.objects if o.room == "kitchen"]
    (sx, sy, _), (fx, fy) = paper.start.pose, paper.door_front("d1", "living")
    places = [(sx + t / 20 * (fx - sx), sy + t / 20 * (fy - sy)) for t in range(21)]
    places.append(paper.room("living").rect.center)
    for p in places:
        for obj in kitchen:
            for pt in samples(obj, 15):
                if math.dist(p, pt) <= OBJECT_RANGE:
                    assert not line_of_sight(paper, wall_list, p, pt), (p, obj.id)


def test_case_study_5_turning_in_the_kitchen_finds_oven_and_freezer(paper):
    d1 = paper.door("d1")
    nx, ny = normal_into(paper, d1, "kitchen")
    x, y = d1.position[0] + 0.9 * nx, d1.position[1] + 0.9 * ny
    seen = set()
    for k in range(0, 360, 2):
        seen |= seen_objects(paper, (x, y, math.atan2(ny, nx) + math.radians(k)), strict=True)
    assert {"Oven", "Freezer"} <= {paper.object(i).object_class for i in seen}
