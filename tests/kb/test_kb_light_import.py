"""``import wrra.kb`` stays light: no pgmpy, torch or rdflib until they are used."""

from __future__ import annotations

import subprocess
import sys


def test_import_does_not_pull_heavy_packages():
    code = (
        "import sys, wrra, wrra.kb\n"
        "kb = wrra.kb.OmicsKB.from_counts({'Kitchen': {'Oven': 1}})\n"
        "kb.room_posterior(['Oven'])\n"
        "names = ('pgmpy', 'torch', 'pymunk', 'pygame', 'rdflib')\n"
        "heavy = [m for m in names if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
