"""Argument checks that run before a command starts its work."""

from __future__ import annotations

import argparse

import pytest

from wrra.commands._checks import check_output_dir, non_negative_int, positive_int
from wrra.errors import CommandError


def test_output_dir_is_created_or_refused(tmp_path) -> None:
    assert check_output_dir(tmp_path / "a" / "b").is_dir()
    afile = tmp_path / "file"
    afile.write_text("x")
    with pytest.raises(CommandError, match=r"--out .*is a file"):
        check_output_dir(afile)
    with pytest.raises(CommandError, match="cannot write there"):
        check_output_dir(afile / "below")


def test_int_types_reject_out_of_range() -> None:
    assert non_negative_int("0") == 0
    with pytest.raises(argparse.ArgumentTypeError, match=">= 0, got -1"):
        non_negative_int("-1")
    with pytest.raises(argparse.ArgumentTypeError, match="whole number"):
        positive_int("1.5")
    with pytest.raises(argparse.ArgumentTypeError, match=">= 1"):
        positive_int("0")
