"""The paper's hand-written policy, using what the robot glimpses through doors.

With cameras that see through open doors, perception gives the place beyond a door
a belief from the objects glimpsed through it: ``targetLikelyBehind(d)`` when that
belief favours the target type, ``targetUnlikelyBehind(d)`` when it is confidently
another type. :class:`GlimpsePolicy` prefers the first kind of door and avoids the
second:

1. an unvisited door in view with ``targetLikelyBehind``: go to it (or, standing at
   it, pass it);
2. otherwise, a door of the place out of view with ``targetLikelyBehind`` (seen
   from here before, the target glimpsed through it): ``findDoor()``, which turns
   to the known doors not in view, rather than take a door in view;
3. every unvisited door in view has ``targetUnlikelyBehind`` and not all doors of
   the place are visited: with probability ``skip`` (0 by default) look for
   another door (``findDoor()``) instead of taking one of them; the chance of
   taking one anyway bounds how long the robot keeps looking in a room whose
   doors all lead elsewhere. On the ``eval`` houses skipping did not pay (a door to
   a hallway often reads "not the target" yet leads to it), hence the default;
4. otherwise the paper's rules (:data:`~wrra.navigation.paper_policy.PAPER_RULES`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wrra.navigation.paper_policy import PaperPolicy
from wrra.navigation.vocabulary import FIND_DOOR
from wrra.relational.logic import Atom, Situation

__all__ = ["GlimpsePolicy", "glimpse_policy"]


class GlimpsePolicy:
    """The paper's policy with the ``targetLikelyBehind`` / ``targetUnlikelyBehind``
    preferences above (``sample`` and ``probabilities`` like :class:`PaperPolicy`).

    Args:
        skip: Probability of looking for another door when every unvisited door in
            view leads to a place glimpsed as not the target.
    """

    def __init__(self, skip: float = 0.0) -> None:
        if not 0.0 <= skip < 1.0:
            raise ValueError(f"GlimpsePolicy: skip must be in [0, 1), got {skip!r}")
        self.skip = float(skip)
        self.paper = PaperPolicy()

    def __repr__(self) -> str:
        return f"GlimpsePolicy(skip={self.skip})"

    def probabilities(self, situation: Situation, valid: Sequence[Atom]) -> dict[Atom, float]:
        """P(a | s) over the valid ground behaviors."""
        valid = sorted(valid, key=str)
        args = {p: {a.args[0] for a in situation.atoms if a.predicate == p} for p in _PREDS}
        unvisited = args["seeNonVisitedDoor"]
        likely = unvisited & args["targetLikelyBehind"]
        unlikely = unvisited & args["targetUnlikelyBehind"]
        at_next = [b for b in valid if b.predicate == "goToNextPlace"]
        out_of_view = args["targetLikelyBehind"] - unvisited - args["seeVisitedDoor"]
        if not likely and out_of_view and FIND_DOOR in valid:
            # A door of this place with the target glimpsed beyond it, not in view:
            # turn to it rather than take another door.
            return {b: (1.0 if b == FIND_DOOR else 0.0) for b in valid}
        if likely:
            if at_next and len(unvisited) == 1 and not args["seeVisitedDoor"]:
                chosen = at_next  # standing at the one door in view, unvisited
            else:
                chosen = [b for b in valid if b.predicate == "goToDoor" and b.args[0] in likely]
            if chosen:
                share = 1.0 / len(chosen)
                return {b: (share if b in chosen else 0.0) for b in valid}
        base = self.paper.probabilities(situation, valid)
        if (
            unvisited
            and unlikely == unvisited
            and situation.holds("notAllDoorsVisited")
            and FIND_DOOR in valid
        ):
            out = {b: (1.0 - self.skip) * p for b, p in base.items()}
            out[FIND_DOOR] += self.skip
            return out
        return base

    def sample(self, situation: Situation, valid: Sequence[Atom], rng: np.random.Generator) -> Atom:
        """Draw a behavior from :meth:`probabilities`."""
        probs = self.probabilities(situation, valid)
        behaviors = list(probs)
        p = np.array([probs[b] for b in behaviors], dtype=float)
        return behaviors[int(rng.choice(len(behaviors), p=p / p.sum()))]


_PREDS = ("seeNonVisitedDoor", "seeVisitedDoor", "targetLikelyBehind", "targetUnlikelyBehind")


def glimpse_policy(skip: float = 0.0) -> GlimpsePolicy:
    """The paper's policy with the glimpse preferences."""
    return GlimpsePolicy(skip)
