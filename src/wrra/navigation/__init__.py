"""wrra.navigation: the relational vocabulary of the robot's search for a room.

The relational core (:mod:`wrra.relational`) knows no domain; this package is the
navigation task's part of it:

* :mod:`~wrra.navigation.vocabulary`: the situation predicates and behaviors, each
  listed once (:data:`NAVIGATION`), and the order situations print in;
* :mod:`~wrra.navigation.spaces`: the env's observation and action spaces;
* :mod:`~wrra.navigation.paper_policy`: the paper's hand-written abstract policy;
* :mod:`~wrra.navigation.flat_features`: fixed-size features for flat agents.

Perception and the env import it; it imports the core (and the knowledge base only
for :class:`FlatFeatures`' default room list), never physics.
"""

from __future__ import annotations

from wrra.navigation.flat_features import FlatFeatures
from wrra.navigation.paper_policy import PAPER_RULES, PaperPolicy
from wrra.navigation.spaces import BehaviorSpace, SituationSpace
from wrra.navigation.vocabulary import (
    BEHAVIORS,
    EXPLORATION,
    FIND_DOOR,
    NAVIGATION,
    PREDICATES,
    parse_behavior,
)

__all__ = [
    "BEHAVIORS",
    "EXPLORATION",
    "FIND_DOOR",
    "NAVIGATION",
    "PAPER_RULES",
    "PREDICATES",
    "BehaviorSpace",
    "FlatFeatures",
    "PaperPolicy",
    "SituationSpace",
    "parse_behavior",
]
