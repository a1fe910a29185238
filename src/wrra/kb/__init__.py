"""The commonsense knowledge base: OMICS location facts in RDF, read with rdflib.

KnowRob-compatible queries (``probability_given``, ``bayes_probability_given``),
place inference by the paper's product rule (numpy closed form, or exact inference
in a pgmpy Bayesian network), and class-hierarchy backoff for unknown classes.

>>> from wrra.kb import OmicsKB
>>> kb = OmicsKB.load()
>>> kb.most_likely_room(["Sofa", "Armchair"])
'LivingRoom'

pgmpy is imported only by the pgmpy engine and :meth:`OmicsKB.bayesian_network`.
"""

from __future__ import annotations

from wrra.errors import KnowledgeBaseError, UnknownConceptError
from wrra.kb.hierarchy import ClassHierarchy
from wrra.kb.names import KNOWROB_NAMESPACES, KNOWROB_NEW, KNOWROB_OLD, constant_name, local_name
from wrra.kb.omics import OmicsKB
from wrra.kb.rdf import write_facts
from wrra.kb.results import Resolution, RoomDistribution

__all__ = [
    "KNOWROB_NAMESPACES",
    "KNOWROB_NEW",
    "KNOWROB_OLD",
    "ClassHierarchy",
    "KnowledgeBaseError",
    "OmicsKB",
    "Resolution",
    "RoomDistribution",
    "UnknownConceptError",
    "constant_name",
    "local_name",
    "write_facts",
]
