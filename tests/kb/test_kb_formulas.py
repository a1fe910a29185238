"""KnowRob's formulas on the tiny knowledge base, against values computed by hand.

Kitchen: Cup ×2, Plate ×1; DiningRoom: Plate ×1, Saucer ×1; N = 5, V = 3, λ = 0.5:
P̂(Cup|K) = 2.5/4.5 = 5/9, P̂(Cup|D) = 0.5/3.5 = 1/7, P̂(Plate|K) = 1.5/4.5 = 1/3,
P̂(Plate|D) = 1.5/3.5 = 3/7, P̂(Saucer|K) = 0.5/4.5 = 1/9, P̂(Saucer|D) = 3/7.
"""

from __future__ import annotations

import math
from fractions import Fraction as F

import numpy as np
import pytest
from kb_files import TINY_COUNTS

from wrra.kb import OmicsKB, UnknownConceptError, constant_name


@pytest.fixture(scope="module")
def kb() -> OmicsKB:
    return OmicsKB.from_counts(TINY_COUNTS)


def test_vocabulary_and_counts(kb):
    assert kb.rooms == ("DiningRoom", "Kitchen")
    assert kb.objects == ("Cup", "Plate", "Saucer")
    assert kb.room_listing_order == ("Kitchen", "DiningRoom")
    assert kb.entries == 5
    assert kb.count("Cup", "Kitchen") == 2
    assert kb.count("Saucer", "Kitchen") == 0
    assert kb.room_entries("DiningRoom") == 2


@pytest.mark.parametrize(
    ("obj", "room", "expected"),
    [
        ("Cup", "Kitchen", F(5, 9)),
        ("Cup", "DiningRoom", F(1, 7)),
        ("Plate", "Kitchen", F(1, 3)),
        ("Plate", "DiningRoom", F(3, 7)),
        ("Saucer", "Kitchen", F(1, 9)),
    ],
)
def test_lidstone(kb, obj, room, expected):
    assert kb.probability_given(obj, room) == pytest.approx(float(expected), abs=1e-15)


def test_lidstone_with_laplace_lambda():
    kb = OmicsKB.from_counts(TINY_COUNTS, lam=1.0)
    # (2 + 1) / (3 + 3) and (0 + 1) / (2 + 3)
    assert kb.probability_given("Cup", "Kitchen") == pytest.approx(0.5, abs=1e-15)
    assert kb.probability_given("Cup", "DiningRoom") == pytest.approx(0.2, abs=1e-15)


def test_bayes_knowrob_semantics_cancels_the_prior(kb):
    # (5/9) / (5/9 + 1/7) = 35/44
    d = kb.bayes_probability_given("Cup")
    assert d["Kitchen"] == pytest.approx(35 / 44, abs=1e-15)
    assert d["DiningRoom"] == pytest.approx(9 / 44, abs=1e-15)
    assert kb.bayes_probability_given("Cup", prior="uniform") == d


def test_bayes_empirical_prior(kb):
    # (5/9 · 3/5) / (5/9 · 3/5 + 1/7 · 2/5) = 35/41
    d = kb.bayes_probability_given("Cup", prior="empirical")
    assert d["Kitchen"] == pytest.approx(35 / 41, abs=1e-15)
    assert d["DiningRoom"] == pytest.approx(6 / 41, abs=1e-15)


def test_product_rule_uniform(kb):
    # K: 5/9 · 1/3 = 5/27, D: 1/7 · 3/7 = 3/49 -> P(K) = 245/326
    post = kb.room_posterior(["Cup", "Plate"])
    assert post["Kitchen"] == pytest.approx(245 / 326, abs=1e-15)
    assert post["DiningRoom"] == pytest.approx(81 / 326, abs=1e-15)
    assert post.most_likely == "Kitchen"


def test_product_rule_is_the_product_of_knowrob_answers(kb):
    # The paper multiplies P(r | o_i) from KnowRob; with a uniform prior that is the same.
    a, b = kb.bayes_probability_given("Saucer"), kb.bayes_probability_given("Plate")
    scores = {r: a[r] * b[r] for r in kb.rooms}
    total = sum(scores.values())
    post = kb.room_posterior(["Saucer", "Plate"])
    for r in kb.rooms:
        assert post[r] == pytest.approx(scores[r] / total, abs=1e-14)


def test_product_rule_empirical(kb):
    # K: 3/5 · 5/27 = 1/9, D: 2/5 · 3/49 = 6/245 -> P(K) = 245/299
    post = kb.room_posterior(["Cup", "Plate"], prior="empirical")
    assert post["Kitchen"] == pytest.approx(245 / 299, abs=1e-15)


def test_repeated_observations_multiply(kb):
    # Two cups: (5/9)^2 vs (1/7)^2 -> 1225 / (1225 + 81)
    post = kb.room_posterior(["Cup", "Cup"])
    assert post["Kitchen"] == pytest.approx(1225 / 1306, abs=1e-15)


def test_many_observations_do_not_underflow(kb):
    post = kb.room_posterior(["Saucer"] * 300 + ["Cup"] * 200)
    # log-odds D:K = 300 log((3/7)/(1/9)) + 200 log((1/7)/(5/9)), by hand in logs
    log_odds = 300 * math.log(27 / 7) + 200 * math.log(9 / 35)
    assert post["DiningRoom"] == pytest.approx(1 / (1 + math.exp(-log_odds)), rel=1e-9)
    assert sum(post.values()) == pytest.approx(1.0, abs=1e-12)


def test_posterior_vector_matches_mapping(kb):
    idx = [kb.object_index["Cup"], kb.object_index["Plate"]]
    vec = kb.room_posterior_vector(idx)
    assert vec[kb.room_index["Kitchen"]] == pytest.approx(245 / 326, abs=1e-15)
    assert isinstance(vec, np.ndarray)
    with pytest.raises(ValueError, match="non-empty"):
        kb.room_posterior_vector([])
    with pytest.raises(ValueError, match="indices"):
        kb.room_posterior_vector([-1])


def test_ties_go_to_the_room_sorted_first():
    kb = OmicsKB.from_counts({"Zeta": {"Box": 1}, "Alpha": {"Box": 1}})
    assert kb.most_likely_room(["Box"]) == "Alpha"


def test_typical_objects(kb):
    # argmax rooms: Cup -> K (35/44); Plate -> D (9/16); Saucer -> D (27/34 > 9/16)
    assert kb.typical_objects("Kitchen") == ("Cup",)
    assert kb.typical_objects("DiningRoom") == ("Saucer", "Plate")


def test_result_is_a_read_only_mapping(kb):
    post = kb.room_posterior(["Cup"])
    assert dict(post) == post.as_dict() == post
    with pytest.raises(TypeError):
        post["Kitchen"] = 1.0  # type: ignore[index]


def test_constants():
    assert constant_name("LivingRoom") == "livingroom"
    assert constant_name("http://knowrob.org/kb/knowrob.owl#BathRoom") == "bathroom"
    assert constant_name("Bowl-Eating") == "bowleating"
    kb = OmicsKB.from_counts({"LivingRoom": {"Sofa": 1}, "BathRoom": {"Toilet": 1}})
    assert kb.room_from_constant("livingroom") == "LivingRoom"
    with pytest.raises(UnknownConceptError, match="livngroom"):
        kb.room_from_constant("livngroom")


@pytest.mark.parametrize("lam", [0, 0.0, -0.5, 1.0000001, 2, float("nan"), True, "0.5", None])
def test_lambda_outside_range_is_rejected(lam):
    with pytest.raises(ValueError, match="lam"):
        OmicsKB.from_counts(TINY_COUNTS, lam=lam)


def test_bad_queries(kb):
    with pytest.raises(ValueError, match="at least one"):
        kb.room_posterior([])
    with pytest.raises(TypeError, match="string"):
        kb.room_posterior("Cup")
    with pytest.raises(ValueError, match="prior"):
        kb.room_posterior(["Cup"], prior="flat")
    with pytest.raises(ValueError, match="prior"):
        kb.room_posterior(["Cup", "Plate"], prior="knowrob")
    with pytest.raises(ValueError, match="engine"):
        kb.room_posterior(["Cup"], engine="torch")
    with pytest.raises(ValueError, match="prior"):
        kb.bayes_probability_given("Cup", prior="flat")
    with pytest.raises(UnknownConceptError, match="Garage"):
        kb.probability_given("Cup", "Garage")
    with pytest.raises(UnknownConceptError, match="room class, not an object"):
        kb.room_posterior(["Kitchen"])
    with pytest.raises(UnknownConceptError, match="object class, not a room"):
        kb.count("Cup", "Cup")


def test_counts_must_be_non_negative_integers():
    with pytest.raises(ValueError, match="non-negative"):
        OmicsKB.from_counts({"Kitchen": {"Cup": -1}})
    with pytest.raises(ValueError, match="non-negative"):
        OmicsKB.from_counts({"Kitchen": {"Cup": 1.5}})


def test_zero_counts_are_no_facts():
    kb = OmicsKB.from_counts({"Kitchen": {"Cup": 1, "Ghost": 0}, "Attic": {"Ghost": 0}})
    assert kb.objects == ("Cup",)
    assert kb.rooms == ("Kitchen",)
