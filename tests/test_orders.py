"""The order-analysis core (gluondiag.orders) on exact signals: band power, shaft angle and
motion, the angle domain, order spectra and bands, and the bearing lines in them."""

from __future__ import annotations

import numpy as np
import pytest

from gluondiag.bearing import BEARING_6205_2RS, bearing_orders
from gluondiag.orders import (
    angle_domain,
    band_power,
    check_samples_per_rev,
    highest_order,
    line_excess,
    line_levels,
    motor_revolutions,
    order_bands,
    order_spectrum,
    pair_contrast,
    remove_lines,
    shaft_band_power,
    shaft_motion,
)
from joint_helpers import FS
from signal_helpers import passes


def test_bearing_orders_are_the_6205_ball_pass_orders():
    orders = bearing_orders()
    assert orders["bpfo"] == pytest.approx(3.5848, abs=1e-4)
    assert orders["bpfi"] == pytest.approx(5.4152, abs=1e-4)
    assert orders["2bpfi"] == pytest.approx(2 * BEARING_6205_2RS.bpfi_ratio)
    assert orders["bpfi+1x"] - orders["bpfi-1x"] == pytest.approx(2.0)


def test_band_power_is_the_hann_windowed_dft_of_each_frame():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(2, 400, 3))
    power, centres, freqs = band_power(x, FS, (1_500.0, 4_500.0), frame=64, hop=10)
    assert power.shape == (2, 34, 3, freqs.size) and power.dtype == np.float32
    assert freqs[0] >= 1_500.0 and freqs[-1] <= 4_500.0 and centres[0] == 32
    taper = np.hanning(65)[:-1]
    frame = x[1, 50:114, 2] * taper  # frame 5 of window 1, channel 2
    spectrum = np.abs(np.fft.rfft(frame)) ** 2
    bins = np.flatnonzero(np.isin(np.fft.rfftfreq(64, 1 / FS), freqs))
    np.testing.assert_allclose(power[1, 5, 2], spectrum[bins], rtol=1e-4)


def test_band_power_refuses_a_band_above_nyquist_and_short_windows():
    with pytest.raises(ValueError, match="Nyquist"):
        band_power(np.zeros((1, 1_000, 1)), 100.0, (1_500.0, 4_500.0))
    with pytest.raises(ValueError, match="n_steps >= 64"):
        band_power(np.zeros((1, 10, 1)), FS, (1_500.0, 4_500.0))


def test_motor_revolutions_count_both_directions_through_the_gear():
    q = np.array([0.0, 0.5, 1.0, 0.5, 0.0])[:, None] * np.array([[1.0, -1.0]])
    turned = motor_revolutions(q, [100.0, 50.0])
    np.testing.assert_allclose(turned[-1], [200.0 / (2 * np.pi), 100.0 / (2 * np.pi)])
    assert np.all(np.diff(turned, axis=0) >= 0)


def test_angle_domain_makes_an_angle_locked_impact_train_periodic_at_any_speed():
    # A shaft speeding up and slowing down; a pulse every 1/3.5848 rev.
    t = np.arange(40_000) / 4_000.0
    revs = 20.0 * (t / t[-1] - np.sin(2 * np.pi * t / t[-1]) / (2 * np.pi))
    envelope = np.convolve(passes(revs, 3.5848), np.ones(3), mode="same")[:, None]
    moving = np.gradient(revs) * 4_000.0 > 0.5
    resampled = angle_domain(envelope, revs, moving, samples_per_rev=32)
    orders, spectrum = order_spectrum(resampled, 32)
    assert orders[np.argmax(spectrum[2:, 0]) + 2] == pytest.approx(3.5848, abs=0.05)
    # in time the line smears over the sweeping rate: no single bin stands out as much
    time_spectrum = np.abs(np.fft.rfft(envelope[:, 0] - envelope.mean())) ** 2
    assert spectrum[2:, 0].max() / np.median(spectrum[2:, 0]) > \
        5 * time_spectrum[2:].max() / np.median(time_spectrum[2:])


def test_angle_domain_with_no_moving_frame_is_empty():
    assert angle_domain(np.ones((5, 2)), np.zeros(5), np.zeros(5, bool), 32).shape == (0, 2)


def test_line_levels_search_at_least_one_bin_and_read_the_local_floor():
    orders = np.arange(201) * 0.05
    spectrum = np.ones((201, 2))
    spectrum[72, 0] = 30.0  # order 3.6, within 2 % of BPFO
    spectrum[90, 1] = 30.0  # order 4.5, far from both targets
    peak, floor = line_levels(orders, spectrum, [3.5848, 5.4152])
    np.testing.assert_allclose(peak / floor, [[30.0, 1.0], [1.0, 1.0]])



def test_line_levels_are_each_lines_largest_bin_and_the_median_of_its_neighbourhood():
    # read for all lines at once: the same values as line by line, odd and even counts alike
    rng = np.random.default_rng(3)
    orders = np.arange(120) * 0.1 + 0.05
    spectrum = rng.exponential(size=(120, 4))
    targets = [0.5, 1.0, 3.5848, 5.4152, 7.23]
    peak, floor = line_levels(orders, spectrum, targets, floor_halfwidth=0.6)
    for k, order in enumerate(targets):
        distance = np.abs(orders - order)
        near = distance <= max(0.02 * order, 1.01 * 0.1)
        assert peak[k].tolist() == spectrum[near].max(axis=0).tolist()
        assert floor[k].tolist() == np.median(spectrum[(distance <= 0.6) & ~near],
                                              axis=0).tolist()
    with pytest.raises(ValueError, match="do not reach the lines at"):
        line_levels(orders, spectrum, [3.5848, 40.0])

def _bpfo_statistics(revolutions: int, seed: int, line: float = 0.0):
    """Raw peak over floor, and the line excess of fixed-width bands, at BPFO of a noise
    envelope (plus a line of amplitude ``line``) over ``revolutions`` turns."""
    rng = np.random.default_rng(seed)
    angle = np.arange(32 * revolutions) / 32
    envelope = rng.normal(size=(angle.size, 1)) + line * np.cos(2 * np.pi * 3.5848 * angle)[:, None]
    orders, spectrum = order_spectrum(envelope, 32)
    raw = np.divide(*line_levels(orders, spectrum, [3.5848], floor_halfwidth=1.0))[0, 0]
    centres, bands, per_band = order_bands(orders, spectrum, 0.1, highest=6.0)
    excess = line_excess(*line_levels(centres, bands, [3.5848], floor_halfwidth=1.0), per_band)
    return raw, excess[0, 0]


def test_a_healthy_line_excess_does_not_grow_with_the_revolutions_but_a_defect_does():
    # The largest raw bin within the slip tolerance is the largest of more noise bins the
    # further the shaft turned: a healthy joint of a faster program looked faultier. Bands of
    # a fixed width in orders keep the healthy statistic's distribution.
    short = np.array([_bpfo_statistics(10, seed) for seed in range(300)])
    long = np.array([_bpfo_statistics(80, seed) for seed in range(300)])
    assert np.mean(long[:, 0]) > 1.3 * np.mean(short[:, 0])
    assert np.mean(long[:, 1]) == pytest.approx(np.mean(short[:, 1]), abs=0.15)
    assert np.std(long[:, 1]) == pytest.approx(np.std(short[:, 1]), rel=0.25)
    # a line of fixed amplitude gains excess as the square root of the revolutions (evidence)
    weak = np.median([_bpfo_statistics(10, seed, line=0.5)[1] for seed in range(50)])
    strong = np.median([_bpfo_statistics(80, seed, line=0.5)[1] for seed in range(50)])
    assert strong / weak == pytest.approx(np.sqrt(8.0), rel=0.3)


def _pair_statistics(kind: str, seed: int, revolutions: int = 100, amplitude: float = 30.0):
    """The pairs' excess (pair_contrast) in the log envelope of an
    angle-domain impact train (32 bins per revolution, exponential background): "ball", a
    defect striking both races in a fifth of the spins, whose rate slips by 1.5 % rms;
    "outer", an outer-race defect; "healthy", the background alone."""
    rng = np.random.default_rng(seed)
    envelope = rng.exponential(size=revolutions * 32)
    if kind == "ball":
        grid = np.arange(0.0, 1.1 * revolutions, 1.0 / BEARING_6205_2RS.bsf_ratio)
        rate = 1.0 + 0.015 * np.sqrt(2.0) * np.sin(2 * np.pi * grid / 5.0 + rng.uniform(0, 7))
        spins = np.cumsum(np.diff(grid, prepend=0.0) / rate) + rng.uniform(0, 1)
        struck = spins[(rng.random(spins.size) < 0.2) & (spins < revolutions - 1)]
        for contact in (struck, struck + 0.5 / BEARING_6205_2RS.bsf_ratio):
            envelope[(contact * 32).astype(int)] += amplitude
    elif kind == "outer":
        envelope[(np.arange(0, revolutions, 1 / BEARING_6205_2RS.bpfo_ratio) * 32).astype(int)] \
            += 0.3 * amplitude
    orders, spectrum = order_spectrum(np.log(envelope)[:, None], 32)
    centres, bands, per_band = order_bands(orders, spectrum, 0.1, highest=15.0)
    contrast = pair_contrast(centres, bands, 2 * BEARING_6205_2RS.bsf_ratio)
    return line_excess(contrast, 1.0, 10 * per_band)[0]


def test_pair_contrast_finds_a_ball_defect_that_strikes_in_a_fifth_of_the_spins():
    healthy = np.array([_pair_statistics("healthy", seed) for seed in range(150)])
    ball = np.array([_pair_statistics("ball", seed) for seed in range(150, 200)])
    outer = np.array([_pair_statistics("outer", seed) for seed in range(200, 250)])
    limit = np.quantile(healthy, 0.99)
    assert abs(np.mean(healthy)) < 0.3                # a contrast of about 1 without pairs
    assert np.mean(ball > limit) >= 0.5               # the pairs stand out
    assert np.mean(outer > limit) <= 0.06             # a race's lines do not make pairs


def test_pair_contrast_of_one_pairs_spectrum_and_of_a_flat_one():
    orders = np.arange(321) * 0.05
    pairs = 1.0 + np.cos(2 * np.pi * orders / 4.71)[:, None]
    assert pair_contrast(orders, np.ones((321, 2)), 4.71) == pytest.approx([1.0, 1.0])
    assert pair_contrast(orders, 1.0 + pairs, 4.71)[0] > 1.8
    assert pair_contrast(orders, 3.0 - pairs, 4.71)[0] < 0.6  # troughs at the multiples


def test_remove_lines_bridges_other_sources_and_keeps_the_bearings_own():
    centres = np.arange(150) * 0.1 + 0.05
    spectrum = np.column_stack([np.linspace(2.0, 1.0, 150), np.ones(150)])
    spectrum[[29, 30], :] = 40.0                   # the shaft's third order
    spectrum[[35, 36], 1] = 30.0                   # the bearing's own BPFO, 3.58
    cleaned = remove_lines(centres, spectrum, [3.0, 3.6], keep=[3.58])
    np.testing.assert_allclose(cleaned[[29, 30], 0], np.linspace(2.0, 1.0, 150)[[29, 30]],
                               rtol=1e-9)
    assert np.all(cleaned[[35, 36], 1] == 30.0)   # within its search: kept, not bridged
    assert np.all(cleaned[:28] == spectrum[:28])  # nothing else moves
    assert remove_lines(centres, spectrum, []).tolist() == spectrum.tolist()
    ends = remove_lines(centres, spectrum, [0.0, 15.0])    # held at the nearest band kept
    assert np.all(ends[0] == spectrum[1]) and np.all(ends[-1] == ends[-4]) and ends[-4, 0] < 1.1


def test_order_bands_average_bins_and_fill_bands_coarser_than_the_resolution():
    orders = np.arange(11) * 0.25               # 4 revolutions: bins 0.25 orders apart
    spectrum = np.arange(11.0)[:, None]
    centres, bands, per_band = order_bands(orders, spectrum, 0.1)
    assert per_band == 1.0 and bands.shape == (26, 1)
    np.testing.assert_allclose(np.interp(orders, centres, bands[:, 0])[1:-1], spectrum[1:-1, 0],
                               atol=0.2)
    wide = np.column_stack([spectrum[:, 0], np.sqrt(spectrum[:, 0]) + 1.0])
    both = order_bands(orders, wide, 0.1)[1]  # each column filled between its own bands, as interp
    filled = np.floor(orders / 0.1 + 1e-9).astype(int)
    for column in range(2):
        assert both[:, column].tolist() == np.interp(centres, centres[filled],
                                                     wide[:, column]).tolist()
    fine = np.arange(101) * 0.01
    centres, bands, per_band = order_bands(fine, np.ones((101, 2)), 0.1, highest=0.5)
    assert per_band == pytest.approx(10.0) and bands.shape == (6, 2) and np.all(bands == 1.0)


def test_a_shaft_moves_where_it_turns_faster_than_the_least_speed_and_not_at_rest():
    """The one rule both diagnosers read: 1 rev/s for 2 s, at rest for 1 s, 0.5 rev/s for 2 s,
    frames 10 samples apart at 10 kHz."""
    t = np.arange(0.0, 5.0, 0.001)
    revolutions = np.where(t < 2, t, np.where(t < 3, 2.0, 2.0 + 0.5 * (t - 3)))
    speed, moving, turned = shaft_motion(revolutions, FS, 10)
    assert np.allclose(speed[(t > 0.1) & (t < 1.9)], 1.0)
    assert not moving[(t > 2.01) & (t < 2.99)].any()
    assert turned == pytest.approx(revolutions[-1])
    _, fast, fast_turned = shaft_motion(revolutions, FS, 10, min_speed=0.75)
    assert not fast[t > 3.01].any() and fast_turned == pytest.approx(2.0, abs=0.01)


def test_windows_give_the_band_power_and_the_shaft_angle_at_the_frames():
    t = np.arange(4_000) / FS
    X = np.stack([np.sin(2 * np.pi * 2_500.0 * t), np.zeros_like(t), 2 * np.pi * 5.0 * t],
                 axis=1)[None]
    power, revolutions = shaft_band_power(X, FS, (2_000.0, 3_000.0), 64, 10, [0, 1], [2],
                                          [3.0])
    direct, centres, _ = band_power(X[:, :, :2], FS, (2_000.0, 3_000.0), 64, 10)
    np.testing.assert_array_equal(power, direct)
    np.testing.assert_allclose(revolutions[0, :, 0], 15.0 * t[centres] - 15.0 * t[centres[0]])


def test_the_highest_order_read_and_the_angle_bins_it_needs():
    orders = bearing_orders()
    highest = highest_order(orders.values(), orders["2bsf"])
    assert highest == pytest.approx(3 * orders["2bsf"] + 0.5)   # the ball's third pair region
    lines_only = highest_order(orders.values(), 1.0)
    assert lines_only == pytest.approx(max(orders.values()) * 1.02 + 1.0)   # 3 x BPFI's floor
    check_samples_per_rev(int(2 * highest) + 1, highest, "the lines")
    with pytest.raises(ValueError, match="samples_per_rev=16 resolves orders up to 8; the "
                                         "lines reach 14.64: use at least 30"):
        check_samples_per_rev(16, highest, "the lines")
