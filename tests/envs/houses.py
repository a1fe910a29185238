"""Small hand-made houses for the behavior tests."""

from __future__ import annotations

import math

from wrra.envs.layout import Door, HouseLayout, HouseObject, Rect, Room, Start


def kitchen_house() -> HouseLayout:
    """A kitchen 7 m long and 2.5 m wide with 0.7 m doors at both ends and furniture
    along its north wall, between a living room and a bedroom (the target).

    ::

        +-----+---------------------------+-----+
        |sofa |   stove fridge dish oven  | bed |
        |     d1                          d2    |
        +-----+---------------------------+-----+
         0    3                           10    13
    """
    objects = (
        HouseObject("sofa1", "Sofa", "living", (1.0, 2.1, 0.0), (1.4, 0.6)),
        HouseObject("stove1", "Stove", "kitchen", (5.0, 2.15, 0.0), (0.6, 0.6)),
        HouseObject("fridge1", "Refrigerator", "kitchen", (6.0, 2.15, 0.0), (0.7, 0.6)),
        HouseObject("dish1", "Dishwasher", "kitchen", (7.0, 2.15, 0.0), (0.6, 0.6)),
        HouseObject("oven1", "Oven", "kitchen", (8.0, 2.15, 0.0), (0.6, 0.6)),
        HouseObject("bed1", "Bed", "bedroom", (12.0, 1.6, 0.0), (1.4, 1.4)),
    )
    return HouseLayout(
        "kitchen-ends",
        (
            Room("living", "LivingRoom", Rect(0, 0, 3, 2.5)),
            Room("kitchen", "Kitchen", Rect(3, 0, 10, 2.5)),
            Room("bedroom", "BedRoom", Rect(10, 0, 13, 2.5)),
        ),
        (
            Door("d1", ("living", "kitchen"), (3.0, 0.8), 0.7),
            Door("d2", ("kitchen", "bedroom"), (10.0, 0.8), 0.7),
        ),
        objects,
        Start("living", (1.5, 1.0, 0.0)),
        "BedRoom",
    ).validate()


def hallway_house() -> HouseLayout:
    """A 2 m by 10 m hallway with objects at both ends and a living room off it."""
    objects = (
        HouseObject("plant1", "PottedPlant", "hall", (0.4, 0.4, 0.0), (0.4, 0.4)),
        HouseObject("plant2", "PottedPlant", "hall", (1.6, 9.6, 0.0), (0.4, 0.4)),
        HouseObject("rack1", "CoatRack", "hall", (0.4, 9.6, 0.0), (0.4, 0.4)),
        HouseObject("sofa1", "Sofa", "living", (5.0, 9.0, 0.0), (1.6, 0.7)),
    )
    return HouseLayout(
        "long-hall",
        (
            Room("hall", "Hallway", Rect(0, 0, 2, 10)),
            Room("living", "LivingRoom", Rect(2, 6, 7, 10)),
        ),
        (Door("d1", ("hall", "living"), (2.0, 7.0), 0.7),),
        objects,
        Start("hall", (1.0, 5.0, math.pi / 2)),
        "LivingRoom",
    ).validate()


def two_doors(objects=(), start=(2.0, 2.0, math.pi)) -> HouseLayout:
    """Room a = [0,4]x[0,4] with doors d1 (to b, east, at y = 1) and d2 (to c, north).

    Not validated, so that a test may wedge the robot against furniture.
    """
    return HouseLayout(
        "two-doors",
        (
            Room("a", "LivingRoom", Rect(0, 0, 4, 4)),
            Room("b", "Kitchen", Rect(4, 0, 8, 4)),
            Room("c", "BedRoom", Rect(0, 4, 4, 7)),
        ),
        (Door("d1", ("a", "b"), (4.0, 1.0), 0.9), Door("d2", ("a", "c"), (3.0, 4.0), 0.9)),
        tuple(objects),
        Start("a", start),
        "Kitchen",
    )


def island_house() -> HouseLayout:
    """A 6 m square dining room filled by a 2.6 m by 4.4 m table, doors in the middle
    of its west and east walls: the way between them goes round the table's ends,
    0.8 m wide, farther from the straight line than a short plan window reaches.

    ::

        +----+------------------+-------+
        |    |    +--------+    |       |
        |    d1   | table  |    d2      |
        |    |    +--------+    |       |
        +----+------------------+-------+
        0    2                  8       11
    """
    return HouseLayout(
        "island",
        (
            Room("west", "Hallway", Rect(0, 0, 2, 6)),
            Room("dining", "DiningRoom", Rect(2, 0, 8, 6)),
            Room("east", "Kitchen", Rect(8, 0, 11, 6)),
        ),
        (
            Door("d1", ("west", "dining"), (2.0, 3.0), 0.8),
            Door("d2", ("dining", "east"), (8.0, 3.0), 0.8),
        ),
        (
            HouseObject("table1", "DiningTable", "dining", (5.0, 3.0, 0.0), (2.6, 4.4)),
            HouseObject("rack1", "CoatRack", "west", (1.0, 5.6, 0.0), (0.4, 0.4)),
            HouseObject("fridge1", "Refrigerator", "east", (10.55, 0.45, 0.0), (0.7, 0.7)),
        ),
        Start("west", (1.0, 1.0, math.pi / 2)),
        "Kitchen",
    ).validate()


def chicane_house() -> HouseLayout:
    """A 2 m by 12 m hallway with shelves from both walls in turn, leaving 0.69 m
    passages: from its near end the laser takes the second shelf's face for the
    hallway's end wall, and the door at the far end (to the target) is out of sight.

    ::

        +-----+--d1-+----------------------+
        |     |          |s2|              |
        |     |   |s1|   +--+         rack d2  bedroom
        +-----+---+--+---------------------+
        0           5     7                12
    """
    return HouseLayout(
        "chicane",
        (
            Room("hall", "Hallway", Rect(0, 0, 12, 2)),
            Room("living", "LivingRoom", Rect(0, 2, 4, 6)),
            Room("bedroom", "BedRoom", Rect(12, 0, 15, 4)),
        ),
        (
            Door("d1", ("hall", "living"), (2.0, 2.0), 0.8),
            Door("d2", ("hall", "bedroom"), (12.0, 1.0), 0.8),
        ),
        (
            HouseObject("shelf1", "Bookshelf", "hall", (5.0, 0.66, 0.0), (0.6, 1.2)),
            HouseObject("shelf2", "Bookshelf", "hall", (7.0, 1.34, 0.0), (0.6, 1.2)),
            HouseObject("rack1", "CoatRack", "hall", (9.0, 0.46, 0.0), (0.4, 0.8)),
            HouseObject("sofa1", "Sofa", "living", (0.5, 5.1, 0.0), (0.9, 1.6)),
            HouseObject("bed1", "Bed", "bedroom", (14.3, 3.2, 0.0), (1.2, 1.4)),
        ),
        Start("living", (2.0, 4.0, -math.pi / 2)),
        "BedRoom",
    ).validate()
