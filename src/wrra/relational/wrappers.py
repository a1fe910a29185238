"""A Gymnasium wrapper over relational envs: abstract situations and behaviors.

It works on any env whose observations are ground :class:`Situation` values and
whose ``info["valid_behaviors"]`` lists the applicable ground behaviors.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from wrra.relational.abstractions import get_abstraction
from wrra.relational.logic import Atom, Situation, is_variable
from wrra.relational.spaces import BehaviorSpace, SituationSpace
from wrra.relational.vocabulary import Vocabulary

__all__ = ["UNBOUND", "AbstractSituations", "inapplicable"]

#: Argument given to a behavior that could not be grounded: the env then sees a
#: well-formed behavior that is not applicable (a no-op step with its penalty).
UNBOUND = "unbound"


def inapplicable(behavior: Atom) -> Atom:
    """``behavior`` with every argument :data:`UNBOUND`: well-formed, never valid."""
    return Atom(behavior.predicate, (UNBOUND,) * behavior.arity)


class AbstractSituations(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Observe abstract situations φ(s); act with abstract behaviors.

    The observation is ``abstract(s)`` (constants replaced by canonically named
    variables); the action an abstract behavior such as ``stack(X, Y)``, grounded by a
    seeded uniform choice among its valid groundings in the current ground situation
    (``info["grounding"]`` says which). An abstract behavior with no valid grounding is
    passed on as an inapplicable behavior (a no-op step with the env's penalty).
    ``info["valid_abstract_behaviors"]`` lists the abstract behaviors that have one.

    Args:
        env: the relational env.
        vocabulary: the task's predicates and behaviors; by default the vocabulary of
            the env's :class:`~wrra.relational.spaces.BehaviorSpace`.
        abstraction: the φ, by name (:mod:`wrra.relational.abstractions`).

    Raises:
        TypeError: no vocabulary given and the env's action space has none.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        vocabulary: Vocabulary | None = None,
        abstraction: str = "renaming",
    ) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(
            self, vocabulary=vocabulary, abstraction=abstraction
        )
        self.phi = get_abstraction(abstraction)
        gymnasium.Wrapper.__init__(self, env)
        if vocabulary is None:
            vocabulary = getattr(env.action_space, "vocabulary", None)
        if not isinstance(vocabulary, Vocabulary):
            raise TypeError(
                f"AbstractSituations: pass vocabulary=...; {env} has no relational "
                f"BehaviorSpace to take it from (action space {env.action_space!r})"
            )
        self.vocabulary = vocabulary
        self.observation_space = SituationSpace(vocabulary, abstract=True)
        self.action_space = BehaviorSpace(vocabulary, abstract=True)
        self._ground: Situation = Situation()
        self._valid: tuple[Atom, ...] = ()
        self._rng = np.random.default_rng(0)

    def _annotate(self, info: dict[str, Any]) -> dict[str, Any]:
        self._valid = tuple(info.get("valid_behaviors", ()))
        info["valid_abstract_behaviors"] = tuple(
            sorted({self.phi.abstract_behavior(b, self._ground) for b in self._valid}, key=str)
        )
        return info

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:
            # A stream of its own, so grounding draws never shift the env's.
            self._rng = np.random.default_rng([seed, 0x5EED])
        self._ground = obs
        return self.phi.abstract(obs), self._annotate(dict(info))

    def step(self, action: Atom | str):
        action = self.vocabulary.parse_behavior(action)
        if not all(is_variable(a) for a in action.args):
            raise ValueError(f"AbstractSituations takes abstract behaviors, got {action}")
        candidates = [g for g in self.phi.grounding(action, self._ground) if g in self._valid]
        if candidates:
            ground = candidates[int(self._rng.integers(len(candidates)))]
        else:
            ground = inapplicable(action)
        obs, reward, terminated, truncated, info = self.env.step(ground)
        self._ground = obs
        info = self._annotate(dict(info))
        info["grounding"] = ground
        return self.phi.abstract(obs), reward, terminated, truncated, info

    @property
    def ground_situation(self) -> Situation:
        """The ground situation behind the last abstract observation."""
        return self._ground
