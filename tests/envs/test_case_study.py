"""The paper's case study (section 3, Fig. 4) in wrra/PaperHouse-v0."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from wrra.envs.case_study import format_case_study, run_case_study

PAPER_SITUATIONS = [
    "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeNoDoors() ∧ notAllDoorsVisited()",
    "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
    " ∧ seeNonVisitedDoor(d1)",
    "inRoom(livingroom) ∧ nonTargetRoom(livingroom) ∧ seeDoors() ∧ notAllDoorsVisited()"
    " ∧ seeNonVisitedDoor(d1) ∧ seeNextPlace(p2)",
    "inUnknownRoom()",
    "inRoom(kitchen) ∧ inTargetRoom()",
]
PAPER_BEHAVIORS = ["findDoor()", "goToDoor(d1)", "goToNextPlace(p2)", "exploration()", None]


def test_meets_the_papers_five_situations_in_order():
    steps, success = run_case_study()
    assert [str(s.situation) for s in steps] == PAPER_SITUATIONS
    assert [None if s.behavior is None else str(s.behavior) for s in steps] == PAPER_BEHAVIORS
    assert success


def test_situation_one_sees_sofa_and_armchair_and_believes_livingroom():
    steps, _ = run_case_study()
    first = steps[0]
    assert {cls for _, cls in first.objects} >= {"Sofa", "Armchair"}
    assert first.believed_room == "LivingRoom"
    last = steps[-1]
    assert {cls for _, cls in last.objects} >= {"Oven", "Freezer"}
    assert last.believed_room == "Kitchen"


def test_text_shows_abstract_situations_and_inference_tables():
    steps, success = run_case_study()
    text = format_case_study(steps, success)
    assert "inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors() ∧ notAllDoorsVisited()" in text
    assert "place inference" in text
    assert text.strip().endswith("Target room reached after 4 behaviors.")


def test_command_renders_one_png_per_step(tmp_path: Path):
    out = tmp_path / "frames"
    proc = subprocess.run(
        [sys.executable, "-m", "wrra.cli", "case-study", "--render", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Situation 5: inRoom(kitchen) ∧ inTargetRoom()" in proc.stdout
    frames = sorted(out.glob("step_*.png"))
    assert len(frames) == 5
    assert all(f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for f in frames)
