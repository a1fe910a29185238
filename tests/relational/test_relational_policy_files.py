"""Versioned JSON files of abstract policies and Q_ab: round trips and bad files."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from wrra.errors import PolicyFormatError
from wrra.relational import AbstractPolicy, Atom, Situation, load_q_abstract, save_q_abstract

P = Situation.parse
A = Atom.parse

SIGMA = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ seeNonVisitedDoor(Y)")
ROW = {A("goToDoor(Y)"): 0.75, A("findDoor()"): 0.25}


def good_policy() -> dict:
    return {
        "format": "wrra.abstract_policy",
        "version": 1,
        "policy": {str(SIGMA): {str(a): p for a, p in ROW.items()}},
    }


def write(tmp_path: Path, content: object, raw: bool = False) -> Path:
    path = tmp_path / "policy.json"
    if raw:
        path.write_bytes(content if isinstance(content, bytes) else str(content).encode())
    else:
        path.write_text(json.dumps(content), encoding="utf-8")
    return path


def test_policy_round_trip(tmp_path: Path) -> None:
    policy = AbstractPolicy(
        {SIGMA: ROW, P("inUnknownRoom()"): {A("exploration()"): 1.0}},
        metadata={"episodes": 3},
    )
    path = policy.save(tmp_path / "p.json")
    loaded = AbstractPolicy.load(path)
    assert loaded == policy
    assert loaded.table[SIGMA] == ROW
    assert loaded.metadata == {"episodes": 3}
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == "wrra.abstract_policy" and data["version"] == 1
    assert data["policy"][str(SIGMA)] == {"findDoor()": 0.25, "goToDoor(Y)": 0.75}
    assert [p.name for p in tmp_path.iterdir()] == ["p.json"]  # no temporary file left


def test_hand_written_file_with_other_names_and_separators(tmp_path: Path) -> None:
    content = {
        "format": "wrra.abstract_policy",
        "version": 1,
        "policy": {
            "seeNonVisitedDoor(D) & inRoom(R) & seeDoors() & nonTargetRoom(R)": {
                "goToDoor(D)": 0.75,
                "findDoor": 0.25,
            }
        },
    }
    assert AbstractPolicy.load(write(tmp_path, content)).table == {SIGMA: ROW}


def test_q_abstract_round_trip(tmp_path: Path) -> None:
    q = {SIGMA: {A("goToDoor(Y)"): 8.5, A("findDoor()"): -1.25}}
    path = save_q_abstract(q, tmp_path / "q.json", metadata={"seed": 1})
    assert load_q_abstract(path) == q
    assert json.loads(path.read_text(encoding="utf-8"))["format"] == "wrra.q_abstract"


def test_failed_write_keeps_the_old_file(tmp_path: Path) -> None:
    path = AbstractPolicy({SIGMA: ROW}).save(tmp_path / "p.json")
    before = path.read_bytes()
    with pytest.raises(TypeError):
        AbstractPolicy({SIGMA: ROW}, metadata={"x": object()}).save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["p.json"]


def mutate(change: Callable[[dict], object]) -> dict:
    data = good_policy()
    change(data)
    return data


BAD_POLICIES = [
    ("not json", b"{not json", "line 1 column 2"),
    ("not utf-8", b"\xff\xfe{}", "not UTF-8"),
    ("a list", [1, 2], "expected a JSON object"),
    ("other format", mutate(lambda d: d.update(format="wrra.q_abstract")), '"format"'),
    ("newer version", mutate(lambda d: d.update(version=2)), "newer"),
    ("version text", mutate(lambda d: d.update(version="1")), "positive integer"),
    ("version zero", mutate(lambda d: d.update(version=0)), "positive integer"),
    ("no policy", mutate(lambda d: d.pop("policy")), 'missing "policy"'),
    ("policy list", mutate(lambda d: d.update(policy=[])), '"policy" must be an object'),
    ("unknown key", mutate(lambda d: d.update(extra=1)), "unknown top-level"),
    ("metadata list", mutate(lambda d: d.update(metadata=[])), '"metadata" must be'),
    ("bad situation", mutate(lambda d: d.update(policy={"inRoom(X": {}})), "situation 'inRoom(X'"),
    ("row list", mutate(lambda d: d.update(policy={"inRoom(X)": []})), "expected an object"),
    (
        "bad behavior",
        mutate(lambda d: d.update(policy={"inRoom(X)": {"goTo(": 1.0}})),
        "behavior 'goTo('",
    ),
    (
        "text probability",
        mutate(lambda d: d.update(policy={"inRoom(X)": {"findDoor()": "1"}})),
        "finite number",
    ),
    (
        "boolean probability",
        mutate(lambda d: d.update(policy={"inRoom(X)": {"findDoor()": True}})),
        "finite number",
    ),
    (
        "negative",
        mutate(
            lambda d: d.update(policy={"inRoom(X)": {"findDoor()": -0.5, "exploration()": 1.5}})
        ),
        "not in [0, 1]",
    ),
    ("sum", mutate(lambda d: d.update(policy={"inRoom(X)": {"findDoor()": 0.5}})), "sum to 0.5"),
    ("empty row", mutate(lambda d: d.update(policy={"inRoom(X)": {}})), "empty"),
    (
        "constant in situation",
        mutate(lambda d: d.update(policy={"inRoom(kitchen)": {"findDoor()": 1.0}})),
        "has constants",
    ),
    (
        "constant in behavior",
        mutate(lambda d: d.update(policy={"inRoom(X)": {"goToDoor(d1)": 1.0}})),
        "has constants",
    ),
    (
        "same situation twice",
        mutate(
            lambda d: d.update(
                policy={"inRoom(X)": {"findDoor()": 1.0}, "inRoom(Y)": {"findDoor()": 1.0}}
            )
        ),
        "same abstract situation",
    ),
    (
        "duplicate key",
        b'{"format": "wrra.abstract_policy", "version": 1, "policy": {}, "policy": {}}',
        "duplicate key 'policy'",
    ),
    (
        "NaN",
        b'{"format": "wrra.abstract_policy", "version": 1, '
        b'"policy": {"inRoom(X)": {"findDoor()": NaN}}}',
        "NaN is not a number JSON allows",
    ),
]


@pytest.mark.parametrize(
    ("case", "content", "problem"), BAD_POLICIES, ids=[c[0] for c in BAD_POLICIES]
)
def test_bad_policy_files(tmp_path: Path, case: str, content: object, problem: str) -> None:
    path = write(tmp_path, content, raw=isinstance(content, bytes))
    with pytest.raises(PolicyFormatError) as info:
        AbstractPolicy.load(path)
    message = str(info.value)
    assert message.startswith(str(path))
    assert problem in message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        AbstractPolicy.load(tmp_path / "nope.json")


def test_policy_file_is_not_a_q_file(tmp_path: Path) -> None:
    path = AbstractPolicy({SIGMA: ROW}).save(tmp_path / "p.json")
    with pytest.raises(PolicyFormatError, match=r"wrra\.q_abstract"):
        load_q_abstract(path)


def test_bad_q_files(tmp_path: Path) -> None:
    path = tmp_path / "q.json"
    base = {"format": "wrra.q_abstract", "version": 1}
    path.write_text(json.dumps({**base, "q_abstract": {"inRoom(X)": {"findDoor()": "x"}}}))
    with pytest.raises(PolicyFormatError, match="value of 'findDoor\\(\\)'"):
        load_q_abstract(path)
    dup = {"seeNonVisitedDoor(Y) ∧ seeNonVisitedDoor(Z)": {"goToDoor(Y)": 1.0, "goToDoor(Z)": 2.0}}
    path.write_text(json.dumps({**base, "q_abstract": dup}))
    with pytest.raises(PolicyFormatError, match="same abstract behavior"):
        load_q_abstract(path)
    path.write_text(json.dumps({**base, "version": 7, "q_abstract": {}}))
    with pytest.raises(PolicyFormatError, match="newer"):
        load_q_abstract(path)
