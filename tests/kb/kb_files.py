"""Tiny hand-made OMICS files in KnowRob's layouts, with hand-computed counts.

The facts (both files hold the same five):

    Kitchen: Cup ×2, Plate ×1        DiningRoom: Plate ×1, Saucer ×1

so N = 5, V = 3, n(Kitchen) = 3, n(DiningRoom) = 2.
"""

from __future__ import annotations

OLD = "http://ias.cs.tum.edu/kb/knowrob.owl#"
NEW = "http://knowrob.org/kb/knowrob.owl#"

TINY_FACTS = [
    ("Kitchen", "Cup"),
    ("Kitchen", "Cup"),
    ("Kitchen", "Plate"),
    ("DiningRoom", "Plate"),
    ("DiningRoom", "Saucer"),
]
TINY_COUNTS = {"Kitchen": {"Cup": 2, "Plate": 1}, "DiningRoom": {"Plate": 1, "Saucer": 1}}


def knowrob_xml(facts, ns: str = OLD, start: int = 0, prefix: str = "OmicsLocations-") -> str:
    """RDF/XML exactly in the layout of KnowRob's locations.rdf (entities, ns1 prefix)."""
    head = (
        '<?xml version="1.0" encoding="UTF-8"?><!DOCTYPE rdf:RDF[\n'
        f"     <!ENTITY ns1 '{ns}'>\n"
        "    <!ENTITY rdf 'http://www.w3.org/1999/02/22-rdf-syntax-ns#'>\n"
        ' ]><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        f'xmlns:ns1="{ns}">\n'
    )
    body = []
    for i, (room, obj) in enumerate(facts, start=start):
        body.append(
            f'    <rdf:Description rdf:about="{ns}{prefix}{i}">\n'
            f'    <ns1:object rdf:resource="{ns}{room}"></ns1:object>\n'
            f'    <ns1:subject rdf:resource="{ns}{obj}"></ns1:subject>\n'
            f'    <rdf:type rdf:resource="{ns}OmicsLocations"></rdf:type>\n'
            "</rdf:Description>\n"
        )
    return head + "".join(body) + "</rdf:RDF>\n"


def turtle(facts, ns: str = NEW) -> str:
    lines = [f"@prefix knowrob: <{ns}> .", ""]
    for i, (room, obj) in enumerate(facts):
        lines.append(
            f"knowrob:OmicsLocations-{i} a knowrob:OmicsLocations ;"
            f" knowrob:subject knowrob:{obj} ; knowrob:object knowrob:{room} ."
        )
    return "\n".join(lines) + "\n"
