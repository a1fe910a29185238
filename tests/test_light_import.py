"""Making and stepping an env imports no torch, pgmpy, stable-baselines3 or pygame."""

from __future__ import annotations

import subprocess
import sys


def test_env_use_stays_light():
    code = (
        "import sys, gymnasium, wrra\n"
        "env = gymnasium.make('wrra/PaperHouse-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "env.step(info['valid_behaviors'][0])\n"
        "names = ('torch', 'pgmpy', 'stable_baselines3', 'pygame', 'sb3_contrib')\n"
        "print(','.join(m for m in names if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
