"""Vocabularies as data, and the declared atom order."""

from __future__ import annotations

import pytest

from wrra.relational import Atom, Situation, Symbol, Vocabulary, abstract, declare_order
from wrra.relational.logic import declared_order

BLOCKS = Vocabulary(
    predicates=(Symbol("on", ("block", "block")), Symbol("clear", ("block",))),
    behaviors=(Symbol("unstack", ("block", "block")), Symbol("wait")),
)


def test_arities_and_lookups() -> None:
    assert BLOCKS.predicate_arity == {"on": 2, "clear": 1}
    assert BLOCKS.behavior_arity == {"unstack": 2, "wait": 0}
    assert BLOCKS.predicate("on").arg_types == ("block", "block")
    with pytest.raises(KeyError):
        BLOCKS.behavior("fly")
    assert str(BLOCKS.behavior("unstack")) == "unstack(block, block)"


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("fly()", "unknown behavior 'fly' (known: unstack/2, wait/0)"),
        ("unstack(a)", "unstack takes 2 argument(s), got 1"),
        ("wait(a)", "wait takes 0 argument(s), got 1"),
        ("unstack(a", "expected ',' or ')'"),
    ],
)
def test_bad_behaviors(text: str, problem: str) -> None:
    with pytest.raises(ValueError, match=problem.replace("(", r"\(").replace(")", r"\)")):
        BLOCKS.parse_behavior(text)


def test_parse_behavior_takes_atoms_and_text_only() -> None:
    assert BLOCKS.parse_behavior("unstack(a, b)") == Atom("unstack", ("a", "b"))
    with pytest.raises(TypeError, match="not int"):
        BLOCKS.parse_behavior(3)  # type: ignore[arg-type]


def test_check_situation_names_the_unknown_atom() -> None:
    assert BLOCKS.check_situation(Situation.parse("on(a, b) ∧ clear(a)"))
    with pytest.raises(ValueError, match="unknown predicate 'holding'"):
        BLOCKS.check_situation(Situation.parse("on(a, b) ∧ holding(c)"))
    with pytest.raises(ValueError, match="clear takes 1"):
        BLOCKS.check_situation(Situation.parse("clear(a, b)"))


def test_a_name_listed_twice_is_refused() -> None:
    with pytest.raises(ValueError, match="predicate 'on' is listed twice"):
        Vocabulary((Symbol("on", ("b",)), Symbol("on")), ())
    with pytest.raises(ValueError, match="not a name"):
        Symbol("not a name")


def test_adding_a_predicate_is_one_entry() -> None:
    bigger = Vocabulary((*BLOCKS.predicates, Symbol("holding", ("block",))), BLOCKS.behaviors)
    assert bigger.check_situation(Situation.parse("holding(c) ∧ clear(a)"))
    assert "``holding(block)``" in bigger.markdown()


def test_declared_predicates_sort_first_in_declaration_order() -> None:
    s = Situation.parse("zzFirst(a) ∧ aaLast(b) ∧ mmMiddle(c)")
    assert str(s) == "aaLast(b) ∧ mmMiddle(c) ∧ zzFirst(a)"  # undeclared: alphabetical
    before = abstract(s)
    declare_order(["zzFirst", "mmMiddle"])
    assert declared_order()[-2:] == ("zzFirst", "mmMiddle")
    assert str(s) == "zzFirst(a) ∧ mmMiddle(c) ∧ aaLast(b)"
    # φ's cached names follow the new order: the first declared predicate's term is X.
    assert abstract(s) != before
    assert str(abstract(s)) == "zzFirst(X) ∧ mmMiddle(Y) ∧ aaLast(Z)"
    declare_order(["mmMiddle", "zzFirst"])  # append-only: no predicate moves
    assert declared_order()[-2:] == ("zzFirst", "mmMiddle")
    with pytest.raises(ValueError, match="not a name"):
        declare_order(["no way"])
