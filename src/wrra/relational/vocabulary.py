"""The relational vocabulary of the navigation task: situation predicates and behaviors.

| predicate | arity | true when |
|---|---|---|
| ``inRoom(r)`` | 1 | ``r`` is the most likely room type of the current place, at P >= 0.5 |
| ``inTargetRoom()`` | 0 | the current place is inferred to be of the target type |
| ``nonTargetRoom(r)`` | 1 | the robot is in ``r`` and ``r`` is not the target type |
| ``inUnknownRoom()`` | 0 | no object has been seen in the current place yet |
| ``seeDoors()`` / ``seeNoDoors()`` | 0 | the door camera sees at least one / no door |
| ``seeNonVisitedDoor(d)`` | 1 | door ``d`` is seen and has not been passed through |
| ``seeVisitedDoor(d)`` | 1 | door ``d`` is seen and has been passed through |
| ``notAllDoorsVisited()``, ``allDoorsVisited()`` | 0 | some / no known door is unvisited |
| ``seeNextPlace(p)`` | 1 | at a door, the robot sees the adjacent place ``p`` through it |
| ``uncertainRoom()`` | 0 | the current place has objects, but no room type reaches posterior 0.5 |
| ``targetLikelyBehind(d)`` | 1 | door ``d`` seen; objects glimpsed through it: target P >= 0.5 |
| ``targetUnlikelyBehind(d)`` | 1 | door ``d`` seen; glimpsed objects: other type P >= 0.5 |

Behaviors: ``findDoor()``, ``goToDoor(d)``, ``goToNextPlace(p)``, ``exploration()``.
"""

from __future__ import annotations

from wrra.relational.logic import PREDICATE_ORDER, Atom

__all__ = [
    "BEHAVIOR_ARITY",
    "EXPLORATION",
    "FIND_DOOR",
    "PREDICATE_ARITY",
    "check_behavior",
    "parse_behavior",
]

PREDICATE_ARITY: dict[str, int] = {
    "inRoom": 1,
    "inTargetRoom": 0,
    "nonTargetRoom": 1,
    "inUnknownRoom": 0,
    "seeDoors": 0,
    "seeNoDoors": 0,
    "notAllDoorsVisited": 0,
    "allDoorsVisited": 0,
    "seeNonVisitedDoor": 1,
    "seeVisitedDoor": 1,
    "seeNextPlace": 1,
    # Probabilistic predicates (perception's thresholds on the place posteriors).
    "uncertainRoom": 0,
    "targetLikelyBehind": 1,
    "targetUnlikelyBehind": 1,
}
assert tuple(PREDICATE_ARITY)[: len(PREDICATE_ORDER)] == PREDICATE_ORDER

BEHAVIOR_ARITY: dict[str, int] = {
    "findDoor": 0,
    "goToDoor": 1,
    "goToNextPlace": 1,
    "exploration": 0,
}

FIND_DOOR = Atom("findDoor")
EXPLORATION = Atom("exploration")


def check_behavior(behavior: Atom) -> Atom:
    """Return ``behavior`` if it names a known behavior with the right arity.

    Raises:
        ValueError: unknown behavior or wrong number of arguments.
    """
    arity = BEHAVIOR_ARITY.get(behavior.predicate)
    if arity is None:
        known = ", ".join(f"{b}/{n}" for b, n in BEHAVIOR_ARITY.items())
        raise ValueError(f"unknown behavior {behavior.predicate!r} (known: {known})")
    if behavior.arity != arity:
        raise ValueError(
            f"behavior {behavior.predicate} takes {arity} argument(s), got {behavior.arity}: "
            f"{behavior}"
        )
    return behavior


def parse_behavior(action: Atom | str) -> Atom:
    """An ``Atom`` or its text (``"goToDoor(d1)"``) as a checked behavior atom.

    Raises:
        ValueError: malformed text, unknown behavior or wrong arity.
        TypeError: neither an ``Atom`` nor a string.
    """
    if isinstance(action, str):
        action = Atom.parse(action)
    elif not isinstance(action, Atom):
        raise TypeError(f"a behavior is an Atom or its text, not {type(action).__name__}")
    return check_behavior(action)
