"""Metrics on hand-made curves whose values were worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.bench.metrics import (
    Estimate,
    MetricInputError,
    area_under_curve,
    asymptotic_performance,
    jumpstart,
    mean_ci,
    moving_average,
    normalized_area_under_curve,
    spl,
    t_half_width,
    time_to_threshold,
    time_to_threshold_ratio,
    total_reward_ratio,
)

# --- SPL ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("success", "p", "ell", "expected"),
    [
        (True, 12.0, 9.0, 0.75),  # 9 / 12
        (True, 9.0, 9.0, 1.0),
        (True, 5.0, 10.0, 1.0),  # shorter than the oracle: capped at 1
        (False, 9.0, 9.0, 0.0),
        (False, 0.0, 0.0, 0.0),
        (True, 0.0, 0.0, 1.0),  # started in a target room, did not move
        (True, 3.0, 0.0, 0.0),  # started in a target room, wandered off and back
        (True, 0.0, 4.0, 1.0),  # odometry said 0 although the oracle needs 4 m
    ],
)
def test_spl_values_and_edge_cases(success, p, ell, expected):
    assert spl(success, p, ell) == pytest.approx(expected)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_spl_rejects_bad_lengths_naming_the_argument(bad):
    with pytest.raises(ValueError, match="path_length"):
        spl(True, bad, 1.0)
    with pytest.raises(ValueError, match="oracle_length"):
        spl(True, 1.0, bad)


# --- jumpstart ----------------------------------------------------------------------


def test_jumpstart_on_hand_made_curves():
    transfer = [1, 1, 0, 1]
    scratch = [0, 0, 1, 1]
    assert jumpstart(transfer, scratch, first=1) == pytest.approx(1.0)
    assert jumpstart(transfer, scratch, first=2) == pytest.approx(1.0)
    assert jumpstart(transfer, scratch, first=3) == pytest.approx(2 / 3 - 1 / 3)
    assert jumpstart(scratch, transfer, first=4) == pytest.approx(0.5 - 0.75)


def test_jumpstart_needs_enough_episodes():
    with pytest.raises(MetricInputError, match="y_scratch has 1 episodes"):
        jumpstart([1, 1], [0], first=2)


# --- time to threshold --------------------------------------------------------------

X = [3, 7, 12, 20, 26, 30]
Y = [0, 1, 0, 1, 1, 1]


@pytest.mark.parametrize(
    ("threshold", "window", "expected"),
    [
        (1.0, 1, 7.0),  # the first success
        (1.0, 2, 26.0),  # windows: .5 .5 .5 1 -> ends at episode 4
        (0.5, 2, 7.0),  # the first full window already has mean .5
        (0.75, 4, 26.0),  # windows: .5 .75 .75 -> ends at episode 4
        (1.0, 4, math.inf),  # never four in a row
        (0.5, 7, math.inf),  # fewer episodes than the window
    ],
)
def test_time_to_threshold_on_hand_made_curve(threshold, window, expected):
    assert time_to_threshold(X, Y, threshold, window) == expected


def test_time_to_threshold_ignores_a_lucky_partial_window():
    # The first episode succeeds, but a 3-window only reaches 2/3 at the end.
    assert time_to_threshold([1, 2, 3, 4], [1, 0, 0, 1], 2 / 3, window=3) == math.inf
    # windows: 1/3, 1/3, 2/3 -> reached at the fifth episode
    assert time_to_threshold([1, 2, 3, 4, 5], [1, 0, 0, 1, 1], 2 / 3, window=3) == 5.0


def test_nine_successes_in_ten_meet_a_threshold_of_point_nine():
    y = [0.0] * 5 + [1.0] * 4 + [0.0] + [1.0] * 5 + [0.0]
    x = np.arange(1, len(y) + 1) * 4
    # episodes 4..13 hold eight successes, episodes 5..14 nine: reached at x[14] = 60
    assert time_to_threshold(x, y, 0.9, window=10) == 60.0


def test_time_to_threshold_rejects_decreasing_x():
    with pytest.raises(MetricInputError, match=r"x\[2\] = 1.0 < x\[1\] = 5.0"):
        time_to_threshold([0, 5, 1], [0, 1, 1], 0.5)


# --- area under the curve -----------------------------------------------------------


def test_area_under_curve_by_hand():
    # trapezoids: 2*(0+1)/2 + 2*(1+1)/2 + 6*(1+0.5)/2 = 1 + 2 + 4.5
    x, y = [0, 2, 4, 10], [0, 1, 1, 0.5]
    assert area_under_curve(x, y) == pytest.approx(7.5)
    assert normalized_area_under_curve(x, y) == pytest.approx(0.75)


def test_area_with_a_repeated_x_and_a_single_point():
    assert area_under_curve([0, 0, 2], [0, 1, 1]) == pytest.approx(2.0)
    assert area_under_curve([5], [0.4]) == 0.0
    assert normalized_area_under_curve([5], [0.4]) == pytest.approx(0.4)
    assert normalized_area_under_curve([5, 5], [0.2, 0.6]) == pytest.approx(0.4)


def test_area_rejects_negative_performance_and_mismatched_lengths():
    with pytest.raises(MetricInputError, match=r"y\[1\] = -1.0"):
        area_under_curve([0, 1], [0, -1])
    with pytest.raises(MetricInputError, match="equally long"):
        area_under_curve([0, 1, 2], [0, 1])
    with pytest.raises(MetricInputError, match="empty"):
        area_under_curve([], [])


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(0, 100), min_size=2, max_size=20),
    st.floats(0, 1),
)
def test_area_of_a_constant_curve_is_height_times_span(steps, c):
    x = np.cumsum(steps)
    y = np.full(x.size, c)
    span = x[-1] - x[0]
    assert area_under_curve(x, y) == pytest.approx(c * span, abs=1e-9)
    assert normalized_area_under_curve(x, y) == pytest.approx(c, abs=1e-9)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(0.01, 50), st.floats(0, 1)), min_size=2, max_size=20))
def test_normalized_area_lies_between_the_curves_extremes(points):
    x = np.cumsum([p[0] for p in points])
    y = np.array([p[1] for p in points])
    value = normalized_area_under_curve(x, y)
    assert y.min() - 1e-12 <= value <= y.max() + 1e-12


# --- asymptote, transfer ratio, moving average --------------------------------------


def test_asymptotic_performance():
    y = [0, 0, 1, 1, 0, 1]
    assert asymptotic_performance(y, last=2) == pytest.approx(0.5)
    assert asymptotic_performance(y, last=3) == pytest.approx(2 / 3)
    assert asymptotic_performance(y, last=10) == pytest.approx(0.5)
    with pytest.raises(MetricInputError, match="last"):
        asymptotic_performance(y, last=0)


@pytest.mark.parametrize(
    ("total_t", "total_s", "expected"),
    [(3.0, 2.0, 1.5), (2.0, 2.0, 1.0), (1.0, 4.0, 0.25), (1.0, 0.0, math.inf)],
)
def test_total_reward_ratio_is_transfer_over_scratch(total_t, total_s, expected):
    assert total_reward_ratio(total_t, total_s) == expected


def test_total_reward_ratio_of_nothing_over_nothing_is_undefined():
    assert math.isnan(total_reward_ratio(0.0, 0.0))
    with pytest.raises(MetricInputError, match="total_scratch"):
        total_reward_ratio(1.0, -1.0)


@pytest.mark.parametrize(
    ("scratch", "transfer", "expected"),
    [(400.0, 100.0, 4.0), (50.0, 100.0, 0.5), (math.inf, 10.0, math.inf), (10.0, math.inf, 0.0)],
)
def test_time_to_threshold_ratio_is_scratch_over_transfer(scratch, transfer, expected):
    assert time_to_threshold_ratio(scratch, transfer) == expected


def test_time_to_threshold_ratio_when_neither_learns_is_undefined():
    assert math.isnan(time_to_threshold_ratio(math.inf, math.inf))
    with pytest.raises(MetricInputError, match="cost_transfer"):
        time_to_threshold_ratio(1.0, math.nan)


def test_threshold_ratio_on_hand_made_curves():
    steps = [10, 20, 30, 40]
    scratch = time_to_threshold(steps, [0, 0, 1, 1], threshold=1.0, window=2)  # 40
    transfer = time_to_threshold(steps, [1, 1, 1, 1], threshold=1.0, window=2)  # 20
    assert time_to_threshold_ratio(scratch, transfer) == 2.0


def test_moving_average_uses_the_episodes_seen_so_far():
    assert moving_average([0, 1, 1, 0, 1], 3) == pytest.approx([0, 0.5, 2 / 3, 2 / 3, 2 / 3])
    assert moving_average([0, 1, 1], 1) == pytest.approx([0, 1, 1])


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=1, max_size=30), st.integers(1, 10))
def test_moving_average_matches_a_direct_mean(y, window):
    got = moving_average(y, window)
    for i in range(len(y)):
        assert got[i] == pytest.approx(np.mean(y[max(0, i - window + 1) : i + 1]), abs=1e-9)


# --- confidence intervals -----------------------------------------------------------


def test_mean_ci_by_hand():
    # mean 2.5, s = sqrt(5/3), se = s/2, t(0.975, 3) = 3.182446
    est = mean_ci([1, 2, 3, 4])
    assert est.mean == pytest.approx(2.5)
    assert est.half_width == pytest.approx(3.182446 * math.sqrt(5 / 3) / 2, rel=1e-6)
    assert est.n == 4
    assert (est.low, est.high) == pytest.approx((2.5 - est.half_width, 2.5 + est.half_width))


def test_mean_ci_edge_cases():
    one = mean_ci([0.7])
    assert one.mean == pytest.approx(0.7) and math.isnan(one.half_width) and one.n == 1
    assert mean_ci([0.3, 0.3, 0.3]).half_width == 0.0
    never = mean_ci([10.0, math.inf])
    assert never.mean == math.inf and math.isnan(never.half_width)
    with pytest.raises(MetricInputError, match="no values"):
        mean_ci([])
    with pytest.raises(MetricInputError, match="nan"):
        mean_ci([1.0, math.nan])
    with pytest.raises(MetricInputError, match="confidence"):
        mean_ci([1.0, 2.0], confidence=1.0)


def test_estimate_format():
    assert Estimate(0.934, 0.041, 5).format() == "0.93 ± 0.04"
    assert Estimate(0.934, math.nan, 1).format() == "0.93"
    assert Estimate(math.inf, math.nan, 3).format() == "∞"


def test_t_half_width_is_scipys_quantile_times_the_standard_error():
    # t(0.975, 4) = 2.776 from a printed table
    assert float(t_half_width(1.0, 5)) == pytest.approx(2.776 / math.sqrt(5), abs=1e-3)
    widths = t_half_width([1.0, 2.0, 1.0], [1, 2, 31])
    assert math.isnan(widths[0])
    assert widths[1] == pytest.approx(12.706 * 2.0 / math.sqrt(2), abs=1e-3)
    assert widths[2] == pytest.approx(2.042 / math.sqrt(31), abs=1e-3)
