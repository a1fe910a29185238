"""The package layers of DESIGN.md section 2, as import-linter contracts in pyproject.toml."""

from __future__ import annotations

import tomllib
from pathlib import Path

from importlinter.cli import lint_imports

_PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def test_every_layer_contract_is_kept(capsys) -> None:
    code = lint_imports(config_filename=str(_PYPROJECT), no_cache=True, no_logo=True)
    report = capsys.readouterr().out
    assert code == 0, report
    contracts = tomllib.loads(_PYPROJECT.read_text())["tool"]["importlinter"]["contracts"]
    assert report.count(" KEPT") == len(contracts) >= 3
