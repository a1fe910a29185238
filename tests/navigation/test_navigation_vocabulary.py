"""The navigation vocabulary: listed once, everything else derived from it."""

from __future__ import annotations

import re
from pathlib import Path

import wrra.relational
from wrra.navigation import BEHAVIORS, NAVIGATION, PAPER_RULES, PREDICATES, FlatFeatures
from wrra.navigation import vocabulary as nav
from wrra.relational import Situation
from wrra.relational.logic import declared_order

CORE = Path(wrra.relational.__file__).parent


def test_the_paper_order_is_declared_and_situations_print_in_it() -> None:
    names = tuple(p.name for p in PREDICATES)
    assert names[:4] == ("inRoom", "inTargetRoom", "nonTargetRoom", "inUnknownRoom")
    assert declared_order()[: len(names)] == names
    s = Situation.parse("seeNextPlace(p2) ∧ seeDoors() ∧ nonTargetRoom(x) ∧ inRoom(x)")
    assert str(s) == "inRoom(x) ∧ nonTargetRoom(x) ∧ seeDoors() ∧ seeNextPlace(p2)"


def test_derived_tables_follow_the_single_list() -> None:
    assert tuple(p.name for p in PREDICATES) == nav.PREDICATE_ORDER
    assert {p.name: p.arity for p in PREDICATES} == nav.PREDICATE_ARITY
    assert nav.BEHAVIOR_ARITY == {
        "findDoor": 0,
        "goToDoor": 1,
        "goToNextPlace": 1,
        "exploration": 0,
    }
    # FlatFeatures has a bit for every predicate without an encoding of its own.
    assert set(FlatFeatures.FLAGS) == set(nav.PREDICATE_ORDER) - {
        "inRoom",
        "seeNonVisitedDoor",
        "seeVisitedDoor",
    }
    for symbol in (*PREDICATES, *BEHAVIORS):
        assert f"``{symbol}``" in (nav.__doc__ or "")


def test_the_paper_rules_use_only_the_vocabulary() -> None:
    for rule in PAPER_RULES:
        NAVIGATION.check_situation(rule.pattern)
        NAVIGATION.check_behavior(rule.behavior)


def test_the_core_names_no_navigation_word() -> None:
    # "exploration" is also the plain word for what ε-greedy does; the rest are names.
    words = {s.name for s in (*PREDICATES, *BEHAVIORS)} - {"exploration"}
    words |= {"livingroom", "kitchen"}
    pattern = re.compile(r"\b(" + "|".join(sorted(words)) + r")\b")
    found = {
        f"{path.name}:{i}: {m.group()}"
        for path in sorted(CORE.glob("*.py"))
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        for m in [pattern.search(line)]
        if m
    }
    assert not found
