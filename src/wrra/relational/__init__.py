"""wrra.relational: the domain-free relational core.

Atoms and situations, vocabularies, abstraction φ, grounding and matching, abstract
policies and their files, and the two-level SARSA learner. Nothing here names a
task's predicates (the navigation task's are in :mod:`wrra.navigation`) or imports
physics; learners run on any env whose observations are :class:`Situation` values
and whose ``info["valid_behaviors"]`` lists the valid ground behaviors.
"""

from wrra.relational.abstraction import (
    MAX_LINKED_TERMS,
    MAX_TERMS,
    AbstractionError,
    abstract,
    abstract_behavior,
    canonical_renaming,
    grounding,
    match,
)
from wrra.relational.abstractions import (
    ABSTRACTIONS,
    RENAMING,
    ROLES,
    Abstraction,
    get_abstraction,
)
from wrra.relational.config import SarsaConfig
from wrra.relational.logic import Atom, Situation, declare_order, is_variable
from wrra.relational.policy import (
    AbstractPolicy,
    Policy,
    RandomPolicy,
    Rule,
    RulePolicy,
    load_q_abstract,
    save_q_abstract,
)
from wrra.relational.policy_text import format_policy, parse_policy_text
from wrra.relational.records import EpisodeRecord
from wrra.relational.sarsa import Decision, TwoLevelSarsa
from wrra.relational.spaces import BehaviorSpace, SituationSpace
from wrra.relational.vocabulary import Symbol, Vocabulary
from wrra.relational.wrappers import AbstractSituations

__all__ = [
    "ABSTRACTIONS",
    "MAX_LINKED_TERMS",
    "MAX_TERMS",
    "RENAMING",
    "ROLES",
    "AbstractPolicy",
    "AbstractSituations",
    "Abstraction",
    "AbstractionError",
    "Atom",
    "BehaviorSpace",
    "Decision",
    "EpisodeRecord",
    "Policy",
    "RandomPolicy",
    "Rule",
    "RulePolicy",
    "SarsaConfig",
    "Situation",
    "SituationSpace",
    "Symbol",
    "TwoLevelSarsa",
    "Vocabulary",
    "abstract",
    "abstract_behavior",
    "canonical_renaming",
    "declare_order",
    "format_policy",
    "get_abstraction",
    "grounding",
    "is_variable",
    "load_q_abstract",
    "match",
    "parse_policy_text",
    "save_q_abstract",
]
