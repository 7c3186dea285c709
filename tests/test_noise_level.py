"""ndo.noise_level: the velocity noise of a log from the log alone, checked against
noise of known size added to smooth motions and to ndo.simulate's measured
velocities, and what it says when it cannot be sure."""

import numpy as np
import pytest

import ndo

H = 1e-3
T = np.arange(6000) * H


def motion(n: int) -> np.ndarray:
    """Smooth velocities of n joints, up to about 2 rad/s."""
    w = 2 * np.pi * np.array([0.4, 1.1, 2.3, 0.7, 1.7, 0.9, 3.1])[:n]
    return 0.7 * np.cos(np.outer(T, w) + np.arange(n))


@pytest.mark.parametrize("sigma", [0.01, 0.05])
def test_white_noise_of_known_size_is_measured(sigma):
    rng = np.random.default_rng(int(sigma * 1e6))
    clean = motion(3)
    level = ndo.noise_level(clean + sigma * rng.standard_normal(clean.shape))
    assert level.samples == len(T)
    assert np.all(level.white), level
    # Four standard errors of the sample (about 7 %).
    assert np.all(np.abs(level.sigma / sigma - 1) <= 4 * level.uncertainty), level.sigma


def test_small_noise_is_measured_where_the_motion_allows_and_bounded_where_not():
    # 1e-4 rad/s under swings of 0.4–2.3 Hz: the third differences hold the
    # noise alone (the motion leaves h³ θ⁽⁴⁾ ≤ 2e-6 there).
    rng = np.random.default_rng(7)
    clean = motion(3)
    level = ndo.noise_level(clean + 1e-4 * rng.standard_normal(clean.shape))
    assert np.all(level.white), level
    assert np.all(np.abs(level.sigma / 1e-4 - 1) <= 4 * level.uncertainty), level.sigma
    # 1e-6 rad/s under a 20 Hz swing: the motion (h³ θ⁽⁴⁾ ≈ 1e-3) swamps it,
    # and the estimate says it is only a bound.
    fast = 0.7 * np.cos(2 * np.pi * 20 * T)[:, None]
    level = ndo.noise_level(fast + 1e-6 * rng.standard_normal(fast.shape))
    assert not level.white[0] and level.sigma[0] > 1e-6
    assert "upper bound" in level.verdict(0)


def test_the_stated_uncertainty_is_the_spread_over_samples():
    rng = np.random.default_rng(3)
    clean = motion(1)
    estimates = [
        ndo.noise_level(clean + 0.01 * rng.standard_normal(clean.shape)) for _ in range(60)
    ]
    spread = np.std([e.sigma[0] for e in estimates]) / 0.01
    stated = estimates[0].uncertainty
    assert 0.7 * stated <= spread <= 1.4 * stated, (spread, stated)


def test_a_clean_log_gives_only_a_small_upper_bound():
    level = ndo.noise_level(motion(2))
    assert not np.any(level.white)
    assert np.all(level.sigma < 1e-3), level.sigma
    assert "upper bound" in level.verdict(0)


def test_quantized_velocities_are_not_called_white():
    level = ndo.noise_level(np.round(motion(2) / 0.01) * 0.01)
    assert not np.any(level.white), level
    assert "quantized" in level.verdict(0)


def test_simulated_velocity_noise_is_found():
    sim = ndo.simulate(duration=6.0, velocity_noise=(0.01, 0.05), seed=4)
    level = ndo.noise_level(sim.dtheta_measured)
    assert np.all(level.white), level
    np.testing.assert_allclose(level.sigma, (0.01, 0.05), rtol=4 * level.uncertainty)
    text = str(level)
    assert "joint 2" in text and "white noise" in text


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (np.zeros(10), "at least 16"),
        (np.full((20, 2), np.nan), "not finite"),
        (np.zeros((20, 2, 2)), "shape"),
    ],
)
def test_bad_input_is_refused_by_name(bad, message):
    with pytest.raises(ValueError, match=message) as info:
        ndo.noise_level(bad)
    assert "dtheta" in str(info.value)
