"""The shipped home knowledge: the paper's published numbers and commonsense."""

from __future__ import annotations

import pytest

from wrra.kb import OmicsKB

# Section 3 of the paper: bayes_probability_given(knowrob:'OmicsLocations', Room,
# knowrob:'Sofa', Pr), in the order KnowRob listed them.
PAPER_SOFA = [
    ("Kitchen", 0.1031101853182014),
    ("DiningRoom", 0.12185749173969258),
    ("BedRoom", 0.12185749173969258),
    ("LivingRoom", 0.3655724752190777),
    ("Hallway", 0.14893693434851316),
    ("BathRoom", 0.1386654216348226),
]
ROOMS = {"Kitchen", "DiningRoom", "BedRoom", "LivingRoom", "Hallway", "BathRoom"}
REQUIRED_OBJECTS = [
    "PottedPlant",
    "Oven",
    "Stove",
    "Freezer",
    "Refrigerator",
    "Dishwasher",
    "Sofa",
    "Armchair",
    "Toilet",
    "Sink",
    "Bed",
    "BedsideTable",
    "Table",
    "Chair",
    "Television",
    "CoffeeTable",
    "Bookshelf",
    "Wardrobe",
    "Dresser",
    "Bathtub",
    "Shower",
    "Microwave",
    "Cupboard",
    "CoatRack",
    "ShoeRack",
    "DiningTable",
    "Sideboard",
    "Towel",
    "WashingMachine",
    "Desk",
    "Lamp",
]


@pytest.fixture(scope="module")
def kb() -> OmicsKB:
    return OmicsKB.load()


def test_paper_sofa_numbers(kb):
    got = kb.bayes_probability_given("Sofa")
    for room, p in PAPER_SOFA:
        assert abs(got[room] - p) <= 1e-12, room


def test_paper_sofa_numbers_print_digit_for_digit(kb):
    got = kb.bayes_probability_given("Sofa")
    assert [repr(got[r]) for r, _ in PAPER_SOFA] == [repr(p) for _, p in PAPER_SOFA]


def test_listing_order_is_the_papers(kb):
    assert kb.room_listing_order == tuple(r for r, _ in PAPER_SOFA)


def test_case_study_place_inference(kb):
    assert kb.most_likely_room(["Sofa", "Armchair"]) == "LivingRoom"
    assert kb.most_likely_room(["Oven", "Freezer"]) == "Kitchen"
    assert kb.most_likely_room(["Sofa", "Armchair"], prior="empirical") == "LivingRoom"


def test_vocabulary(kb):
    assert set(kb.rooms) == ROOMS
    assert set(REQUIRED_OBJECTS) <= set(kb.objects)
    assert 30 <= len(kb.objects) <= 60
    assert all(o in kb.hierarchy for o in kb.objects)


@pytest.mark.parametrize(
    ("room", "objects"),
    [
        ("Kitchen", ["Oven", "Stove", "Refrigerator", "Freezer", "Dishwasher", "Microwave"]),
        ("BathRoom", ["Toilet", "Bathtub", "Shower", "Towel"]),
        ("BedRoom", ["Bed", "BedsideTable", "Wardrobe", "Dresser"]),
        ("LivingRoom", ["Sofa", "Armchair", "Television", "CoffeeTable"]),
        ("Hallway", ["CoatRack", "ShoeRack"]),
        ("DiningRoom", ["DiningTable", "Sideboard"]),
    ],
)
def test_typical_objects_are_most_likely_in_their_room(kb, room, objects):
    typical = kb.typical_objects(room)
    for obj in objects:
        assert obj in typical
        d = kb.bayes_probability_given(obj)
        assert max(d, key=d.__getitem__) == room


def test_every_object_is_typical_of_exactly_one_room(kb):
    listed = [o for r in kb.rooms for o in kb.typical_objects(r)]
    assert sorted(listed) == sorted(kb.objects)
    assert all(kb.typical_objects(r) for r in kb.rooms)


def test_ambiguous_objects_are_spread(kb):
    assert kb.count("Sink", "Kitchen") > 0 and kb.count("Sink", "BathRoom") > 0
    for obj in ("Chair", "Table", "Lamp"):
        assert sum(1 for r in kb.rooms if kb.count(obj, r) > 0) >= 3, obj


def test_load_is_cached(kb):
    assert OmicsKB.load() is kb
    assert OmicsKB.load(lam=0.5) is kb


def test_room_constants(kb):
    assert kb.room_from_constant("livingroom") == "LivingRoom"
    assert kb.room_from_constant("bathroom") == "BathRoom"
