"""Knowledge bases pickle (envs holding them are pickled and sent to workers)."""

from __future__ import annotations

import pickle

from wrra.kb import OmicsKB


def test_shipped_kb_unpickles_to_the_cached_instance():
    kb = OmicsKB.load()
    assert pickle.loads(pickle.dumps(kb)) is kb


def test_other_kb_round_trips_with_the_same_answers():
    kb = OmicsKB.from_counts(
        {"Kitchen": {"Oven": 3, "Chair": 1}, "BedRoom": {"Bed": 2, "Chair": 2}},
        subclass_of=[("GasOven", "Oven")],
    )
    copy = pickle.loads(pickle.dumps(kb))
    assert copy is not kb
    assert copy.rooms == kb.rooms and dict(copy.room_index) == dict(kb.room_index)
    # Lidstone by hand: P(Chair|Kitchen) = (1 + .5) / (4 + .5 * 3), P(Chair|BedRoom) = 2.5/5.5
    assert copy.probability_given("Chair", "Kitchen") == 1.5 / 5.5
    assert copy.room_posterior(["GasOven", "Chair"]) == kb.room_posterior(["GasOven", "Chair"])
    assert copy.resolve("GasOven").used == "Oven"
