"""Where the shipped data (``data/omics``, ``data/layouts``) lives."""

from __future__ import annotations

import os
import sys
from pathlib import Path


def data_dir() -> Path:
    """Return the folder holding ``omics/`` and ``layouts/``.

    Looked up in order: ``$WRRA_DATA``, the source checkout's ``data/`` (editable
    installs and a plain checkout), then ``<prefix>/share/wrra/data`` (wheels).
    """
    env = os.environ.get("WRRA_DATA")
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parents[2] / "data"
    if checkout.is_dir():
        return checkout
    installed = Path(sys.prefix) / "share" / "wrra" / "data"
    if installed.is_dir():
        return installed
    raise FileNotFoundError(
        f"wrra's data folder was not found (looked in {checkout} and {installed}); "
        "set WRRA_DATA to the folder that holds omics/ and layouts/"
    )
