"""The paper's hand-written generic abstract policy for the navigation task.

>>> from wrra.relational import Situation
>>> policy = PaperPolicy()
>>> s = Situation.parse("inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ "
...     "notAllDoorsVisited() ∧ seeNonVisitedDoor(d1) ∧ seeNextPlace(p2)")
>>> policy.decide(s)[1]
(Atom.parse('goToNextPlace(p2)'),)
"""

from __future__ import annotations

from collections.abc import Sequence

from wrra.navigation.vocabulary import NAVIGATION
from wrra.relational.policy import Rule, RulePolicy

__all__ = ["PAPER_RULES", "PaperPolicy"]

#: The generic abstract policy of the paper's case study (§3), first matching rule
#: wins. Rules marked "paper" are stated in the paper; the others are ours, so that
#: the robot can backtrack and finish in any house.
PAPER_RULES: tuple[Rule, ...] = (
    # paper, situation 3: at an unvisited door, the next place in view.
    Rule.parse("seeNonVisitedDoor(Y) ∧ seeNextPlace(Z)", "goToNextPlace(Z)"),
    # paper, situation 2: an unvisited door in view.
    Rule.parse("seeNonVisitedDoor(Y)", "goToDoor(Y)"),
    # paper, situation 1 (and ours: doors known but no unvisited one in view).
    Rule.parse("notAllDoorsVisited()", "findDoor()"),
    # ours: every door of this place was used but what it holds does not yet say
    # which room it is; look at it before leaving (a target room with one weak clue
    # would otherwise be passed by).
    Rule.parse("allDoorsVisited() ∧ uncertainRoom()", "exploration()"),
    # ours: every door of this place was used; backtrack through one.
    Rule.parse("allDoorsVisited() ∧ seeNextPlace(Z)", "goToNextPlace(Z)"),
    Rule.parse("allDoorsVisited() ∧ seeVisitedDoor(Y)", "goToDoor(Y)"),
    Rule.parse("allDoorsVisited()", "findDoor()"),
    # paper, situation 4: nothing seen in a new place yet. Before its exploration the
    # situation holds no door atom, so only this rule matches; once an exploration
    # found no object the door atoms appear and the rules above, which come first,
    # lead the robot out (a room without objects must not be explored forever).
    Rule.parse("inUnknownRoom()", "exploration()"),
    # ours: a room whose doors are not described (e.g. right after entering).
    Rule.parse("seeNextPlace(Z)", "goToNextPlace(Z)"),
    Rule.parse("seeVisitedDoor(Y)", "goToDoor(Y)"),
    Rule.parse("seeNoDoors()", "findDoor()"),
)


class PaperPolicy(RulePolicy):
    """The paper's generic abstract policy: :data:`PAPER_RULES`, first match wins.

    Args:
        rules: the ordered rules; :data:`PAPER_RULES` by default.
    """

    def __init__(self, rules: Sequence[Rule] = PAPER_RULES) -> None:
        super().__init__(rules, vocabulary=NAVIGATION)
