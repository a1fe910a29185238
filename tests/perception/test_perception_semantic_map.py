"""Semantic-map export: networkx nodes and edges, RDF triples parsed back from Turtle."""

from __future__ import annotations

import pickle

import pytest
import rdflib
from perception_stubs import TableKB, obj, percept, result
from rdflib import RDF, XSD, Literal, Namespace

from wrra.perception import KNOWROB, WRRA, SemanticMap, SituationInference
from wrra.relational.logic import Atom

KR = Namespace(KNOWROB)
WR = Namespace(WRRA)


@pytest.fixture
def semantic_map() -> SemanticMap:
    """Living room p1 (sofa, armchair) -d1- bedroom p2 (bed); p3 seen beyond d2."""
    inference = SituationInference(TableKB(), "Kitchen")
    inference.reset(
        percept([obj("sofa1", "Sofa"), obj("armchair1", "Armchair")], ["d1"], at_door="d1")
    )
    inference.update(
        Atom("goToNextPlace", ("p2",)), result(crossed="d1", seen=[obj("bed1", "Bed")])
    )
    inference.update(Atom("goToDoor", ("d2",)), result(doors=["d1", "d2"], at_door="d2"))
    return inference.semantic_map


def test_snapshot_values(semantic_map: SemanticMap) -> None:
    assert [(p.id, p.room, p.visited) for p in semantic_map.places] == [
        ("p1", "LivingRoom", True),
        ("p2", "Bedroom", True),
        ("p3", None, False),
    ]
    assert [(d.id, d.visited, d.places) for d in semantic_map.doors] == [
        ("d1", True, ("p1", "p2")),
        ("d2", False, ("p2", "p3")),
    ]
    assert semantic_map.place("p3").posterior_dict() == {}
    with pytest.raises(KeyError, match="p9"):
        semantic_map.place("p9")
    assert pickle.loads(pickle.dumps(semantic_map)) == semantic_map


def test_networkx_export(semantic_map: SemanticMap) -> None:
    g = semantic_map.to_networkx()
    kinds = {n: a["kind"] for n, a in g.nodes(data=True)}
    assert kinds == {
        "place:p1": "place",
        "place:p2": "place",
        "place:p3": "place",
        "door:d1": "door",
        "door:d2": "door",
        "object:sofa1": "object",
        "object:armchair1": "object",
        "object:bed1": "object",
        "concept:Sofa": "concept",
        "concept:Armchair": "concept",
        "concept:Bed": "concept",
        "concept:Bedroom": "concept",
        "concept:Kitchen": "concept",
        "concept:LivingRoom": "concept",
    }
    assert g.graph["current_place"] == "p2"
    assert g.nodes["place:p2"]["current"] is True
    connected = {
        (frozenset((u, v)), a["door"]) for u, v, a in g.edges(data=True) if a["kind"] == "connected"
    }
    assert connected == {
        (frozenset(("place:p1", "place:p2")), "d1"),
        (frozenset(("place:p2", "place:p3")), "d2"),
    }
    at = {frozenset((u, v)) for u, v, a in g.edges(data=True) if a["kind"] == "at"}
    assert at == {
        frozenset(e)
        for e in [
            ("door:d1", "place:p1"),
            ("door:d1", "place:p2"),
            ("door:d2", "place:p2"),
            ("door:d2", "place:p3"),
            ("object:sofa1", "place:p1"),
            ("object:armchair1", "place:p1"),
            ("object:bed1", "place:p2"),
        ]
    }
    edge = g.get_edge_data("place:p1", "concept:LivingRoom")["isA"]
    assert edge["probability"] == pytest.approx(42 / 49)
    assert edge["believed"] is True
    assert g.get_edge_data("place:p1", "concept:Kitchen")["isA"]["believed"] is False
    # Only the bed: P(Bedroom | bed) = 0.8.
    assert g.get_edge_data("place:p2", "concept:Bedroom")["isA"]["probability"] == pytest.approx(
        0.8
    )
    assert g.get_edge_data("object:bed1", "concept:Bed")["isA"]["probability"] == 1.0
    assert not any(g.has_edge("place:p3", f"concept:{r}") for r in TableKB.rooms)


def test_turtle_parses_back(semantic_map: SemanticMap) -> None:
    text = semantic_map.to_turtle()
    assert "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#>" in text
    g = rdflib.Graph().parse(data=text, format="turtle")
    assert set(g.subjects(RDF.type, WR.Place)) == {WR.p1, WR.p2, WR.p3}
    assert set(g.subjects(RDF.type, WR.Door)) == {WR.d1, WR.d2}
    assert (WR.sofa1, RDF.type, KR.Sofa) in g
    assert (WR.bed1, WR.at, WR.p2) in g
    assert (WR.p1, WR.believedRoom, KR.LivingRoom) in g
    assert (WR.p3, WR.believedRoom, None) not in g
    assert (WR.d1, WR.visited, Literal(True)) in g
    assert (WR.d2, WR.visited, Literal(False)) in g
    assert (WR.p1, WR.connectedTo, WR.p2) in g
    assert (WR.p2, WR.connectedTo, WR.p1) in g
    assert (WR.p3, WR.visited, Literal(False)) in g
    assert (WR["map"], WR.currentPlace, WR.p2) in g

    rows = g.query(
        """
        SELECT ?obj ?cls WHERE {
            ?obj wrra:at wrra:p1 ; a ?cls .
            FILTER (STRSTARTS(STR(?cls), STR(knowrob:)))
        }
        """,
        initNs={"wrra": WR, "knowrob": KR},
    )
    assert {(str(o), str(c)) for o, c in rows} == {
        (WRRA + "sofa1", KNOWROB + "Sofa"),
        (WRRA + "armchair1", KNOWROB + "Armchair"),
    }
    rows = g.query(
        """
        SELECT ?room ?p WHERE {
            wrra:p1 wrra:hasRoomBelief ?b . ?b wrra:roomClass ?room ; wrra:probability ?p .
        }
        """,
        initNs={"wrra": WR},
    )
    probs = {str(room).removeprefix(KNOWROB): p for room, p in rows}
    assert all(p.datatype == XSD.double for p in probs.values())
    assert {r: p.toPython() for r, p in probs.items()} == pytest.approx(
        {"LivingRoom": 42 / 49, "Bedroom": 6 / 49, "Kitchen": 1 / 49}
    )


def test_empty_map_exports() -> None:
    empty = SemanticMap()
    assert empty.to_networkx().number_of_nodes() == 0
    g = rdflib.Graph().parse(data=empty.to_turtle(), format="turtle")
    assert set(g.subjects(RDF.type, WR.Place)) == set()
    assert (WR["map"], RDF.type, WR.SemanticMap) in g
