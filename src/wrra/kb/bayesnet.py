"""The place-inference Bayesian network in pgmpy (imported only when used).

Structure: one ``Room`` node whose states are the room classes, with one binary child
per object class (state 1: "an object of this class is observed"). The child's CPD is
the Lidstone estimate, ``P(child = 1 | r) = P̂(o | r)``. Observing classes
``o1..on`` sets each child to 1 and leaves the others unobserved, so exact inference
gives ``P(r | o1..on) ∝ P(r) · Π_i P̂(o_i | r)``: the paper's product rule. A node
can take one value, so each class is observed at most once.

pgmpy's inference stack imports torch (seconds), so this module imports pgmpy inside
its functions.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

__all__ = [
    "ROOM_NODE",
    "build_network",
    "query_posterior",
    "room_node_name",
    "variable_elimination",
]

#: Name of the room variable (``Room_`` if an object class is itself called ``Room``).
ROOM_NODE = "Room"


def _import_pgmpy():
    # pgmpy 1.1 warns about its own deprecated modules while importing itself.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        from pgmpy.factors.discrete import TabularCPD
        from pgmpy.inference import VariableElimination
        from pgmpy.models import DiscreteBayesianNetwork
    return DiscreteBayesianNetwork, TabularCPD, VariableElimination


def variable_elimination(model):
    """pgmpy's exact-inference engine for ``model``."""
    return _import_pgmpy()[2](model)


def room_node_name(objects: Sequence[str]) -> str:
    """The room variable's name, chosen not to clash with an object class."""
    name = ROOM_NODE
    taken = set(objects)
    while name in taken:
        name += "_"
    return name


def build_network(
    rooms: Sequence[str],
    objects: Sequence[str],
    likelihood: np.ndarray,
    prior: np.ndarray,
):
    """A ``DiscreteBayesianNetwork`` Room → object children with the given CPDs.

    Args:
        rooms: Room classes (the Room node's states, in this order).
        objects: Object classes (one binary child each).
        likelihood: ``P̂(o | r)``, shape ``(len(rooms), len(objects))``.
        prior: ``P(r)``, shape ``(len(rooms),)``.
    """
    DiscreteBayesianNetwork, TabularCPD, _ = _import_pgmpy()

    room = room_node_name(objects)
    n_rooms = len(rooms)
    model = DiscreteBayesianNetwork()
    model.add_node(room)
    model.add_edges_from((room, obj) for obj in objects)
    room_states = {room: list(rooms)}
    cpds = [
        TabularCPD(
            room, n_rooms, np.asarray(prior, float).reshape(n_rooms, 1), state_names=room_states
        )
    ]
    for j, obj in enumerate(objects):
        seen = np.asarray(likelihood[:, j], dtype=float)
        cpds.append(
            TabularCPD(
                obj,
                2,
                np.vstack([1.0 - seen, seen]),
                evidence=[room],
                evidence_card=[n_rooms],
                state_names={obj: [0, 1], **room_states},
            )
        )
    model.add_cpds(*cpds)
    return model


def query_posterior(
    inference, room: str, observed: Sequence[str], rooms: Sequence[str]
) -> list[float]:
    """``P(room | observed children = 1)`` by pgmpy's exact inference, in ``rooms`` order."""
    factor = inference.query(
        variables=[room], evidence={obj: 1 for obj in observed}, show_progress=False
    )
    states = factor.state_names[room]
    values = np.asarray(factor.values, dtype=float)
    by_state = dict(zip(states, values.tolist(), strict=True))
    total = float(sum(by_state.values()))
    return [by_state[r] / total for r in rooms]
