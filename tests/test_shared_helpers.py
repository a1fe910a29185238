"""The small shared helpers: angle wrapping, atomic writes, markdown tables."""

from __future__ import annotations

import math
import os
import stat

import pytest
from hypothesis import given
from hypothesis import strategies as st

from wrra.angles import wrap_angle
from wrra.files import atomic_write_bytes, atomic_write_text
from wrra.markdown import markdown_table


@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_wrap_angle_is_in_range_and_same_direction(a: float) -> None:
    w = wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-6)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-6)


def test_atomic_write_respects_umask_and_leaves_no_temp(tmp_path) -> None:
    old = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "a.txt", "hello")
    finally:
        os.umask(old)
    assert path.read_text() == "hello"
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_atomic_write_failure_keeps_old_file_and_cleans_up(tmp_path) -> None:
    target = tmp_path / "a.bin"
    target.write_bytes(b"old")

    with pytest.raises(TypeError):
        atomic_write_bytes(target, "not bytes")  # type: ignore[arg-type]
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.bin"]


def test_markdown_table_escapes_and_checks_width() -> None:
    table = markdown_table(["x", "y"], [["a|b", 2]])
    assert table.splitlines() == ["| x | y |", "|---|---|", "| a\\|b | 2 |"]
    with pytest.raises(ValueError, match="2 cells"):
        markdown_table(["x", "y", "z"], [[1, 2]])


def test_atomic_write_refuses_to_replace_what_is_not_a_regular_file(tmp_path) -> None:
    folder = tmp_path / "folder"
    folder.mkdir()
    with pytest.raises(FileExistsError, match="not a regular file"):
        atomic_write_text(folder, "x")
    assert folder.is_dir()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder"]
