"""wrra.relational: atoms and situations, abstraction and grounding, abstract
policies and the two-level SARSA learner.

Nothing here imports physics; learners run on any env whose observations are
:class:`Situation` values and whose ``info["valid_behaviors"]`` lists the valid
ground behaviors.
"""

from wrra.relational.abstraction import (
    AbstractionError,
    abstract,
    abstract_behavior,
    canonical_renaming,
    grounding,
    match,
)
from wrra.relational.config import SarsaConfig
from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.policy import (
    PAPER_RULES,
    AbstractPolicy,
    PaperPolicy,
    Policy,
    RandomPolicy,
    Rule,
    load_q_abstract,
    save_q_abstract,
)
from wrra.relational.records import EpisodeRecord
from wrra.relational.sarsa import TwoLevelSarsa
from wrra.relational.spaces import BehaviorSpace, SituationSpace
from wrra.relational.wrappers import AbstractSituations, FlatFeatures

__all__ = [
    "PAPER_RULES",
    "AbstractPolicy",
    "AbstractSituations",
    "AbstractionError",
    "Atom",
    "BehaviorSpace",
    "EpisodeRecord",
    "FlatFeatures",
    "PaperPolicy",
    "Policy",
    "RandomPolicy",
    "Rule",
    "SarsaConfig",
    "Situation",
    "SituationSpace",
    "TwoLevelSarsa",
    "abstract",
    "abstract_behavior",
    "canonical_renaming",
    "grounding",
    "is_variable",
    "load_q_abstract",
    "match",
    "save_q_abstract",
]
