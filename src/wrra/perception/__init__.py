"""wrra.perception: sensor records → semantic map → ground relational situations.

* :mod:`~wrra.perception.detections`: the typed sensor records the world produces.
* :mod:`~wrra.perception.place_inference`: the paper's product rule over the
  objects of a place, through the knowledge base.
* :mod:`~wrra.perception.pose_estimate`: odometry corrected at door markers.
* :mod:`~wrra.perception.placement`: which place a detection lies in.
* :mod:`~wrra.perception.semantic_map`: the topological and conceptual map of the
  paper's Fig. 2, with networkx and RDF (Turtle) export.
* :mod:`~wrra.perception.situation_inference`: the ground situation of each step,
  the applicable behaviors and the door that leads to a next place.
"""

from __future__ import annotations

from wrra.perception.detections import (
    BehaviorResult,
    DoorDetection,
    ObjectDetection,
    Outcome,
    Percept,
    Pose,
    SensorFrame,
)
from wrra.perception.place_inference import (
    PlaceBelief,
    PlaceInference,
    RoomKB,
    most_likely_room,
)
from wrra.perception.pose_estimate import DoorLandmark, FrameLog, PoseEstimator
from wrra.perception.semantic_map import (
    KNOWROB,
    WRRA,
    Connection,
    DoorNode,
    MapBuilder,
    ObjectNode,
    PerceptionError,
    PlaceNode,
    SemanticMap,
)
from wrra.perception.situation_inference import SituationInference

__all__ = [
    "KNOWROB",
    "WRRA",
    "BehaviorResult",
    "Connection",
    "DoorDetection",
    "DoorLandmark",
    "DoorNode",
    "FrameLog",
    "MapBuilder",
    "ObjectDetection",
    "ObjectNode",
    "Outcome",
    "Percept",
    "PerceptionError",
    "PlaceBelief",
    "PlaceInference",
    "PlaceNode",
    "Pose",
    "PoseEstimator",
    "RoomKB",
    "SemanticMap",
    "SensorFrame",
    "SituationInference",
    "most_likely_room",
]
