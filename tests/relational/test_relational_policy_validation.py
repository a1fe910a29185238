"""Hostile and broken policy and Q_ab files: refused with PolicyFormatError naming the
row, never a traceback from the parser; a run's two files are one unit."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest
from fake_env import chain_env
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wrra.errors import PolicyFormatError
from wrra.navigation import NAVIGATION
from wrra.relational import (
    MAX_TERMS,
    AbstractPolicy,
    SarsaConfig,
    Situation,
    TwoLevelSarsa,
    load_q_abstract,
)
from wrra.relational.policy import RUN_ID

SIGMA = "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ seeNonVisitedDoor(Y)"


def policy_file(tmp_path: Path, rows: object, fmt: str = "wrra.abstract_policy") -> Path:
    body = "policy" if fmt == "wrra.abstract_policy" else "q_abstract"
    path = tmp_path / "policy.json"
    path.write_text(json.dumps({"format": fmt, "version": 1, body: rows}), encoding="utf-8")
    return path


ROWS_REFUSED_WITH_A_VOCABULARY = [
    ("unknown behavior", {SIGMA: {"fly()": 1.0}}, "unknown behavior 'fly'"),
    ("wrong arity", {SIGMA: {"goToDoor(X, Y)": 1.0}}, "goToDoor takes 1 argument"),
    ("unknown predicate", {"flying(X)": {"findDoor()": 1.0}}, "unknown predicate 'flying'"),
]

ROWS_ALWAYS_REFUSED = [
    ("free variable", {SIGMA: {"goToDoor(Q)": 1.0}}, "variable(s) Q that the situation"),
    ("second free variable", {"inUnknownRoom()": {"goToDoor(Y)": 1.0}}, "written X"),
    ("no rows", {}, "no rows"),
]


@pytest.mark.parametrize(
    ("case", "rows", "problem"),
    ROWS_REFUSED_WITH_A_VOCABULARY + ROWS_ALWAYS_REFUSED,
    ids=[c[0] for c in ROWS_REFUSED_WITH_A_VOCABULARY + ROWS_ALWAYS_REFUSED],
)
@pytest.mark.parametrize("kind", ["policy", "q"])
def test_bad_rows_are_refused_naming_the_row(
    tmp_path: Path, case: str, rows: dict, problem: str, kind: str
) -> None:
    fmt = "wrra.abstract_policy" if kind == "policy" else "wrra.q_abstract"
    path = policy_file(tmp_path, rows, fmt)
    with pytest.raises(PolicyFormatError) as info:
        if kind == "policy":
            AbstractPolicy.load(path, vocabulary=NAVIGATION)
        else:
            load_q_abstract(path, vocabulary=NAVIGATION)
    message = str(info.value)
    assert message.startswith(str(path)) and problem in message
    if rows:
        assert f"row {next(iter(rows))!r}" in message


@pytest.mark.parametrize(
    "rows", [r for _, r, _ in ROWS_REFUSED_WITH_A_VOCABULARY], ids=lambda r: str(r)[:30]
)
def test_without_a_vocabulary_only_the_form_is_checked(tmp_path: Path, rows: dict) -> None:
    assert len(AbstractPolicy.load(policy_file(tmp_path, rows))) == 1


def test_an_argument_outside_the_situation_is_the_next_variable(tmp_path: Path) -> None:
    # What the learner writes when a valid door is not in the situation (inUnknownRoom()).
    rows = {"inUnknownRoom()": {"goToDoor(X)": 0.5, "exploration()": 0.5}}
    policy = AbstractPolicy.load(policy_file(tmp_path, rows), vocabulary=NAVIGATION)
    s = Situation.parse("inUnknownRoom()")
    valid = [NAVIGATION.parse_behavior(b) for b in ("goToDoor(d4)", "exploration()")]
    assert set(policy.probabilities(s, valid).values()) == {0.5}


@pytest.mark.parametrize(
    ("data", "problem"),
    [
        (b'{"format": "wrra.abstract_policy", "version": 1' + b"0" * 300 + b"}", "digits"),
        (b"[" * 100_000 + b"]" * 100_000, "nested deeper than 64"),
        (b'{"format": "wrra.abstract_policy", "version": 1, "policy": {"\xff": {}}}', "UTF-8"),
        (
            b'{"format": "wrra.abstract_policy", "version": 1, '
            b'"policy": {"inRoom(X)": {"findDoor()": 1e400}}}',
            "finite number",
        ),
    ],
    ids=["huge integer", "deep nesting", "not UTF-8", "overflowing float"],
)
@pytest.mark.parametrize("kind", ["policy", "q"])
def test_parser_limits(tmp_path: Path, data: bytes, problem: str, kind: str) -> None:
    if kind == "q":
        data = data.replace(b"wrra.abstract_policy", b"wrra.q_abstract")
        data = data.replace(b'"policy"', b'"q_abstract"')
    path = tmp_path / "file.json"
    path.write_bytes(data)
    with pytest.raises(PolicyFormatError, match=problem):
        if kind == "policy":
            AbstractPolicy.load(path)
        else:
            load_q_abstract(path)


def test_a_situation_over_the_size_limit_is_refused_quickly(tmp_path: Path) -> None:
    doors = " ∧ ".join(f"seeVisitedDoor(D{i})" for i in range(MAX_TERMS + 10))
    path = policy_file(tmp_path, {f"inRoom(R) ∧ {doors}": {"findDoor()": 1.0}})
    with pytest.raises(PolicyFormatError, match=f"over the limit of {MAX_TERMS}"):
        AbstractPolicy.load(path)
    # Just under the limit loads (unary situations cost O(n log n)).
    doors = " ∧ ".join(f"seeVisitedDoor(D{i})" for i in range(MAX_TERMS - 1))
    path = policy_file(tmp_path, {f"inRoom(R) ∧ {doors}": {"goToDoor(D7)": 1.0}})
    assert len(AbstractPolicy.load(path, vocabulary=NAVIGATION)) == 1


# --- fuzzing -------------------------------------------------------------------------

ATOM_TEXT = st.sampled_from(
    ["inRoom(X)", "seeNonVisitedDoor(Y)", "seeDoors()", "fly()", "goToDoor(Q)", "inRoom(", "x y"]
)
KEYS = st.one_of(st.lists(ATOM_TEXT, min_size=1, max_size=3).map(" ∧ ".join), st.text(max_size=8))
BEHAVIORS = st.sampled_from(
    ["findDoor()", "goToDoor(Y)", "goToDoor(X)", "goToDoor(Q)", "fly()", "exploration", "(", ""]
)
LEAVES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=False),
    st.text(max_size=5),
)
VALUES = st.recursive(
    LEAVES, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(KEYS, inner, max_size=3)
)
ROWS = st.dictionaries(BEHAVIORS, st.one_of(st.floats(0, 1), LEAVES), max_size=4)
BODIES = st.one_of(st.dictionaries(KEYS, ROWS, max_size=4), VALUES)
DOCUMENTS = st.fixed_dictionaries(
    {},
    optional={
        "format": st.sampled_from(["wrra.abstract_policy", "wrra.q_abstract", "x"]),
        "version": st.one_of(st.just(1), LEAVES),
        "policy": BODIES,
        "q_abstract": BODIES,
        "metadata": VALUES,
        "extra": VALUES,
    },
)


def _load_both(path: Path) -> None:
    for load in (AbstractPolicy.load, load_q_abstract):
        for vocabulary in (None, NAVIGATION):
            try:
                load(path, vocabulary=vocabulary)
            except PolicyFormatError as exc:
                assert str(exc).startswith(str(path))


@settings(max_examples=300, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(DOCUMENTS)
def test_fuzzed_policy_json_fails_only_with_policy_format_error(
    tmp_path: Path, document: dict
) -> None:
    path = tmp_path / "fuzz.json"
    path.write_text(json.dumps(document, ensure_ascii=False), encoding="utf-8")
    _load_both(path)


@settings(max_examples=300, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200), st.integers(0, 160))
def test_fuzzed_bytes_fail_only_with_policy_format_error(
    tmp_path: Path, junk: bytes, cut: int
) -> None:
    good = json.dumps(
        {"format": "wrra.abstract_policy", "version": 1, "policy": {SIGMA: {"findDoor()": 1}}}
    ).encode()
    path = tmp_path / "fuzz.json"
    path.write_bytes(good[:cut] + junk + good[cut:])
    _load_both(path)


# --- a run's files are one unit ---------------------------------------------------------


def trained(seed: int) -> TwoLevelSarsa:
    agent = TwoLevelSarsa(SarsaConfig(seed=seed))
    agent.learn(chain_env(), 3, progress=False)
    return agent


def test_both_files_share_a_run_id_and_transfer(tmp_path: Path) -> None:
    run_id = trained(0).save(tmp_path / "policy.json", tmp_path / "q.json")
    for name in ("policy.json", "q.json"):
        data = json.loads((tmp_path / name).read_text(encoding="utf-8"))
        assert data["metadata"][RUN_ID] == run_id
    agent = TwoLevelSarsa.from_transfer(
        SarsaConfig(), tmp_path / "policy.json", tmp_path / "q.json", vocabulary=NAVIGATION
    )
    assert agent.q_abstract_table() == load_q_abstract(tmp_path / "q.json")


def test_a_policy_beside_the_q_table_of_another_run_is_refused(tmp_path: Path) -> None:
    trained(0).save(tmp_path / "policy.json", tmp_path / "q.json")
    trained(1).save(tmp_path / "policy2.json", tmp_path / "q2.json")
    with pytest.raises(PolicyFormatError, match="saved together"):
        TwoLevelSarsa.from_transfer(SarsaConfig(), tmp_path / "policy2.json", tmp_path / "q.json")


def test_a_save_stopped_between_the_files_cannot_be_transferred(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    trained(0).save(tmp_path / "policy.json", tmp_path / "q.json")

    def killed(self: AbstractPolicy, path: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(AbstractPolicy, "save", killed)
    with pytest.raises(KeyboardInterrupt):
        trained(1).save(tmp_path / "policy.json", tmp_path / "q.json")
    monkeypatch.undo()
    with pytest.raises(PolicyFormatError, match="saved together"):
        TwoLevelSarsa.from_transfer(SarsaConfig(), tmp_path / "policy.json", tmp_path / "q.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["policy.json", "q.json"]


def test_saved_files_respect_the_umask(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        trained(0).save(tmp_path / "policy.json", tmp_path / "q.json")
    finally:
        os.umask(old)
    for name in ("policy.json", "q.json"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["policy.json", "q.json"]
