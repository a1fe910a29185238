"""Strict JSON reading: every hostile input is the caller's exception, never a traceback."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from wrra.errors import LayoutError
from wrra.jsonfile import MAX_INT_DIGITS, MAX_NESTING, parse_json, read_json


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"a": 1, "a": 2}', "duplicate key 'a'"),
        ('{"a": NaN}', "NaN is not a number"),
        ("[" + "9" * (MAX_INT_DIGITS + 1) + "]", f"{MAX_INT_DIGITS + 1} digits"),
        ("[" * 100_000 + "]" * 100_000, f"deeper than {MAX_NESTING}"),
        ('{"a": 1', "line 1 column 8"),
    ],
)
def test_hostile_json_is_the_callers_error(text: str, message: str) -> None:
    with pytest.raises(LayoutError, match=r"^f\.json: ") as err:
        parse_json(text, "f.json", LayoutError)
    assert message in str(err.value)


def test_brackets_inside_strings_do_not_count_as_nesting() -> None:
    assert parse_json('{"a": "' + "[" * 1000 + '"}', "f", LayoutError) == {"a": "[" * 1000}


def test_non_utf8_and_missing_files(tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(LayoutError, match="not UTF-8 text"):
        read_json(bad, LayoutError)
    with pytest.raises(LayoutError, match="cannot be read"):
        read_json(tmp_path / "missing.json", LayoutError)


@given(st.binary(max_size=200))
def test_any_bytes_parse_or_raise_the_callers_error(data: bytes) -> None:
    try:
        parse_json(data, "f", LayoutError)
    except LayoutError as exc:
        assert str(exc).startswith("f: ")
