"""The relational vocabulary of the navigation task: situation predicates and behaviors.

Each predicate and behavior is one entry of :data:`PREDICATES` or :data:`BEHAVIORS`
(name, argument types, meaning); everything else (the print order of situations,
arity checks, spaces, the table below) is derived from them. Argument types are
``room`` (a room-type constant such as ``livingroom``), ``door`` (a layout door id
such as ``d1``) and ``place`` (``p1``, ``p2``, … in order of first sighting).

>>> from wrra.relational import Situation
>>> NAVIGATION.check_behavior(Atom.parse("goToDoor(d1)"))
Atom.parse('goToDoor(d1)')
>>> str(Situation.parse("seeDoors() ∧ inRoom(livingroom)"))
'inRoom(livingroom) ∧ seeDoors()'

"""

from __future__ import annotations

from wrra.relational.logic import Atom, declare_order
from wrra.relational.vocabulary import Symbol, Vocabulary

__all__ = [
    "BEHAVIORS",
    "BEHAVIOR_ARITY",
    "EXPLORATION",
    "FIND_DOOR",
    "NAVIGATION",
    "PREDICATES",
    "PREDICATE_ARITY",
    "PREDICATE_ORDER",
    "check_behavior",
    "parse_behavior",
]

#: The situation predicates, in the paper's order (situations print in it).
PREDICATES: tuple[Symbol, ...] = (
    Symbol(
        "inRoom",
        ("room",),
        "``room`` is the most likely room type of the current place, at posterior >= 0.5",
    ),
    Symbol("inTargetRoom", (), "the current place is inferred to be of the target type"),
    Symbol("nonTargetRoom", ("room",), "the robot is in ``room`` and it is not the target type"),
    Symbol("inUnknownRoom", (), "no object has been seen in the current place yet"),
    Symbol("seeDoors", (), "the door camera sees at least one door of the current place"),
    Symbol("seeNoDoors", (), "the door camera sees no door of the current place"),
    Symbol("notAllDoorsVisited", (), "some known door of the current place is unvisited"),
    Symbol("allDoorsVisited", (), "no known door of the current place is unvisited"),
    Symbol("seeNonVisitedDoor", ("door",), "``door`` is seen and has not been passed through"),
    Symbol("seeVisitedDoor", ("door",), "``door`` is seen and has been passed through"),
    Symbol(
        "seeNextPlace", ("place",), "at a door, the robot sees the adjacent ``place`` through it"
    ),
    # Probabilistic predicates: perception's thresholds on the place posteriors.
    Symbol("uncertainRoom", (), "the current place has objects, but no room type reaches 0.5"),
    Symbol(
        "targetLikelyBehind",
        ("door",),
        "``door`` is seen; the objects glimpsed through it give the target P >= 0.5",
    ),
    Symbol(
        "targetUnlikelyBehind",
        ("door",),
        "``door`` is seen; the objects glimpsed through it give another type P >= 0.5",
    ),
)

#: The behaviors (ground actions; the abstract ones have variables).
BEHAVIORS: tuple[Symbol, ...] = (
    Symbol("findDoor", (), "search the room until the door camera sees a new door"),
    Symbol("goToDoor", ("door",), "drive to the front of ``door``"),
    Symbol("goToNextPlace", ("place",), "pass through the door into the adjacent ``place``"),
    Symbol("exploration", (), "look around the room for objects"),
)

NAVIGATION = Vocabulary(PREDICATES, BEHAVIORS)
"""The navigation vocabulary: pass it where the core asks for one (policy files,
spaces, wrappers)."""

# Situations print in the paper's order, and φ names variables in it.
declare_order(NAVIGATION.predicate_names)

PREDICATE_ORDER: tuple[str, ...] = NAVIGATION.predicate_names
PREDICATE_ARITY = NAVIGATION.predicate_arity
BEHAVIOR_ARITY = NAVIGATION.behavior_arity

FIND_DOOR = Atom("findDoor")
EXPLORATION = Atom("exploration")

check_behavior = NAVIGATION.check_behavior
parse_behavior = NAVIGATION.parse_behavior

__doc__ = (__doc__ or "") + NAVIGATION.markdown() + "\n"
