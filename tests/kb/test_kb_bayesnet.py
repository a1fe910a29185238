"""The pgmpy Bayesian network: structure, and agreement with the numpy closed form."""

from __future__ import annotations

from fractions import Fraction as F

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kb_files import TINY_COUNTS

from wrra.kb import OmicsKB

pytest.importorskip("pgmpy")


def test_network_structure_and_cpds():
    kb = OmicsKB.from_counts(TINY_COUNTS)
    bn = kb.bayesian_network()
    assert set(bn.nodes()) == {"Room", "Cup", "Plate", "Saucer"}
    assert set(bn.edges()) == {("Room", "Cup"), ("Room", "Plate"), ("Room", "Saucer")}
    cpd = bn.get_cpds("Cup")
    rooms = cpd.state_names["Room"]
    seen = {r: cpd.values[1][i] for i, r in enumerate(rooms)}  # P(Cup = 1 | Room)
    assert seen["Kitchen"] == pytest.approx(5 / 9, abs=1e-15)
    assert seen["DiningRoom"] == pytest.approx(1 / 7, abs=1e-15)
    prior = kb.bayesian_network(prior="empirical").get_cpds("Room")
    states = prior.state_names["Room"]
    assert prior.values[states.index("Kitchen")] == pytest.approx(3 / 5, abs=1e-15)


def test_room_node_is_renamed_when_an_object_is_called_room():
    kb = OmicsKB.from_counts({"Attic": {"Room": 1, "Box": 1}, "Cellar": {"Box": 2}})
    assert "Room_" in kb.bayesian_network().nodes()
    assert kb.room_posterior(["Room"], engine="pgmpy")["Attic"] == pytest.approx(
        kb.room_posterior(["Room"])["Attic"], abs=1e-12
    )


def test_pgmpy_engine_refuses_repeated_classes():
    kb = OmicsKB.from_counts(TINY_COUNTS)
    with pytest.raises(ValueError, match=r"at most once.*Cup"):
        kb.room_posterior(["Cup", "Cup"], engine="pgmpy")


def _exact(counts: dict[str, dict[str, int]], observed: list[str], empirical: bool) -> dict:
    # Independent exact rational computation of the product rule.
    rooms = [r for r in counts if sum(counts[r].values())]
    objects = sorted({o for r in rooms for o, n in counts[r].items() if n})
    lam = F(1, 2)
    n_total = sum(sum(counts[r].values()) for r in rooms)
    scores = {}
    for r in rooms:
        n_r = sum(counts[r].values())
        s = F(n_r, n_total) if empirical else F(1)
        for o in observed:
            s *= (counts[r].get(o, 0) + lam) / (n_r + lam * len(objects))
        scores[r] = s
    total = sum(scores.values())
    return {r: float(s / total) for r, s in scores.items()}


tables = st.dictionaries(
    keys=st.sampled_from(["Kitchen", "Hall", "Bath", "Attic"]),
    values=st.dictionaries(
        keys=st.sampled_from(["Cup", "Sofa", "Bed", "Lamp", "Sink"]),
        values=st.integers(0, 6),
        min_size=1,
    ),
    min_size=1,
).filter(lambda t: any(sum(row.values()) for row in t.values()))


@settings(max_examples=25, deadline=None)
@given(table=tables, data=st.data(), empirical=st.booleans())
def test_numpy_and_pgmpy_agree_on_random_tables(table, data, empirical):
    kb = OmicsKB.from_counts(table)
    observed = data.draw(
        st.lists(st.sampled_from(kb.objects), min_size=1, max_size=len(kb.objects), unique=True)
    )
    prior = "empirical" if empirical else "uniform"
    fast = kb.room_posterior(observed, prior=prior)
    exact = kb.room_posterior(observed, prior=prior, engine="pgmpy")
    reference = _exact(table, observed, empirical)
    for room in kb.rooms:
        assert abs(fast[room] - exact[room]) <= 1e-12
        assert abs(fast[room] - reference[room]) <= 1e-12


@settings(max_examples=40, deadline=None)
@given(table=tables, data=st.data())
def test_numpy_product_rule_with_repeats_matches_exact_fractions(table, data):
    kb = OmicsKB.from_counts(table)
    observed = data.draw(st.lists(st.sampled_from(kb.objects), min_size=1, max_size=15))
    fast = kb.room_posterior(observed)
    reference = _exact(table, observed, empirical=False)
    vector = kb.room_posterior_vector([kb.object_index[o] for o in observed])
    for room in kb.rooms:
        assert abs(fast[room] - reference[room]) <= 1e-12
        assert abs(vector[kb.room_index[room]] - reference[room]) <= 1e-12


def test_shipped_kb_engines_agree_on_the_paper_house():
    kb = OmicsKB.load()
    house = ["PottedPlant", "Oven", "Stove", "Freezer", "Refrigerator", "Dishwasher", "Sofa"]
    for k in (1, 2, 4, len(house)):
        fast = kb.room_posterior(house[:k])
        exact = kb.room_posterior(house[:k], engine="pgmpy")
        assert max(abs(fast[r] - exact[r]) for r in kb.rooms) <= 1e-12
