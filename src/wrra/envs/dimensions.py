"""The robot's and the house's fixed dimensions, in metres: one home for every reader.

Layout validation, the generator, the oracle and the world's defaults
(:class:`wrra.envs.config.WorldConfig`: robot radius, wall thickness, door front and
pass distances, planner clearance) read these values from here. The module imports no
physics, so every layer may use it.

The robot is a disc of :data:`ROBOT_RADIUS`; it needs :data:`PASSAGE_CLEARANCE` free on
each side to pass a gap, so the narrowest door it can use is :data:`MIN_DOOR_WIDTH`
(``2 * (ROBOT_RADIUS + PASSAGE_CLEARANCE)``).

>>> MIN_DOOR_WIDTH == 2 * (ROBOT_RADIUS + PASSAGE_CLEARANCE)
True
"""

from __future__ import annotations

import math

__all__ = [
    "DOOR_CLEARANCE",
    "DOOR_FRONT_DISTANCE",
    "DOOR_WALL_MARGIN",
    "MAX_COORDINATE",
    "MAX_LAYOUT_DOORS",
    "MAX_LAYOUT_OBJECTS",
    "MAX_LAYOUT_ROOMS",
    "MAX_ROTATION",
    "MIN_DOOR_WIDTH",
    "MIN_ROOM_SIDE",
    "PASSAGE_CLEARANCE",
    "PASS_DISTANCE",
    "ROBOT_RADIUS",
    "WALL_THICKNESS",
]

#: The robot is a disc of this radius.
ROBOT_RADIUS = 0.25
#: Free space the robot needs on each side of its disc to pass a gap; the planner
#: keeps this margin between the disc and obstacles.
PASSAGE_CLEARANCE = 0.05
#: The narrowest door gap the robot can pass: its diameter plus the clearance each side.
MIN_DOOR_WIDTH = 2 * (ROBOT_RADIUS + PASSAGE_CLEARANCE)
#: Walls are this thick, centred on the room rectangles' edges.
WALL_THICKNESS = 0.10
#: Wall left standing on each side of a door gap, within the shared wall.
DOOR_WALL_MARGIN = 0.15
#: No object footprint may come closer than this to a door's centre: the robot stops
#: :data:`DOOR_FRONT_DISTANCE` in front of a door and must be able to turn there.
DOOR_CLEARANCE = 1.2
#: A door's front point lies this far from its centre along the normal.
DOOR_FRONT_DISTANCE = 0.7
#: Passing a door ends this far inside the next room along the normal.
PASS_DISTANCE = 0.9
#: The smallest room side: a room must hold the robot and its walls.
MIN_ROOM_SIDE = 1.0
#: Every coordinate and length of a layout lies within this many metres of 0: a house
#: fits in a 2 km square, and the physics and the renderer stay in floating-point range.
MAX_COORDINATE = 1000.0
#: Every angle of a layout (the start heading, object rotations) lies within this many
#: radians of 0 (two turns), so that no behavior spins through 1e17 radians.
MAX_ROTATION = 2 * math.tau
#: The most rooms a layout may have: far beyond any house, small enough that validation,
#: rendering and planning stay quick.
MAX_LAYOUT_ROOMS = 256
#: The most objects a layout may have.
MAX_LAYOUT_OBJECTS = 4096
#: The most doors a layout may have.
MAX_LAYOUT_DOORS = 1024
