"""KnowRob's own ``knowrob_omics/rdf/locations.rdf`` loads unchanged.

That file is not ours and is not in this repository: point ``WRRA_KNOWROB_LOCATIONS``
at a copy to run this test (it is skipped otherwise).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from wrra.kb import OmicsKB, UnknownConceptError

PATH = os.environ.get("WRRA_KNOWROB_LOCATIONS")


@pytest.mark.skipif(not PATH or not Path(PATH).is_file(), reason="WRRA_KNOWROB_LOCATIONS unset")
def test_knowrob_locations_file_loads():
    kb = OmicsKB.from_rdf(PATH)
    assert kb.entries > 0 and "Kitchen" in kb.rooms
    d = kb.bayes_probability_given("Refrigerator")
    assert sum(d.values()) == pytest.approx(1.0, abs=1e-12)
    if "Sofa" not in kb.objects:
        with pytest.raises(UnknownConceptError):
            kb.bayes_probability_given("Sofa")
