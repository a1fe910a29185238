"""The paper's hand-written policy plus one rule: prefer a door the target is glimpsed behind.

With cameras that see through open doors, perception gives the place beyond a door a
belief from the objects glimpsed through it, and says ``targetLikelyBehind(d)`` when
that belief favours the target type. :data:`GLIMPSE_RULES` puts "go to such a door"
right after the paper's "pass the door you stand at" rule, ahead of choosing any
unvisited door at random.

>>> print(GLIMPSE_RULES[1])
seeNonVisitedDoor(Y) ∧ targetLikelyBehind(Y) -> goToDoor(Y)
"""

from __future__ import annotations

from wrra.relational.policy import PAPER_RULES, PaperPolicy, Rule

__all__ = ["GLIMPSE_RULES", "glimpse_policy"]

#: The paper's rules with "prefer a door with targetLikelyBehind" second.
GLIMPSE_RULES: tuple[Rule, ...] = (
    PAPER_RULES[0],
    Rule.parse("targetLikelyBehind(Y) ∧ seeNonVisitedDoor(Y)", "goToDoor(Y)"),
    *PAPER_RULES[1:],
)


def glimpse_policy() -> PaperPolicy:
    """The paper's policy with the ``targetLikelyBehind`` rule."""
    return PaperPolicy(GLIMPSE_RULES)
