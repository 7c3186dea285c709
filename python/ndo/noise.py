"""How noisy a log's velocities are, from the log itself (docs/theory.md §12).

A measured velocity is ω_k = θ̇(t_k) + n_k. Differencing it m times over the
samples multiplies white noise's variance by C(2m, m) (20 for m = 3, 70 for
m = 4) and a smooth motion by h^m: at kHz rates the motion vanishes from the
differences long before the noise does (a 2 Hz swing of 0.7 rad/s leaves
h² θ⃛ ≈ 1e-4 rad/s in the second differences, h³ θ⁽⁴⁾ ≈ 1.4e-6 in the third).
So σ is estimated from the third differences, robustly (the median absolute
deviation, so that torque steps, impacts and the odd outlier do not count),
and checked against the fourth:

- if the two agree, the differences hold white noise and little else: σ is
  measured, to the statistical uncertainty of the sample;
- if the third is clearly smaller, the motion itself is still in the second
  differences (or the noise is low-passed): σ₂ is then only an upper bound;
- if the third is clearly larger, the noise is rougher than white (quantized
  or aliased), and σ₂ is again only an estimate.

σ describes the noise at the highest frequencies, the ones a high-gain
observer passes on: low-passed noise reads lower than its total spread
(white noise through a first-order filter with its pole at 0.9 reads about
its level at the Nyquist frequency), and the two estimates still agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Variance gains of white noise under the third and fourth differences.
GAIN_3, GAIN_4 = 20.0, 70.0
#: The MAD's scale to a Gaussian σ.
MAD_SCALE = 1.482602218505602
#: Asymptotic variance of the MAD estimate of σ, times the sample count, over σ².
MAD_VARIANCE = 1.3604
#: How much neighbouring differences sharing samples inflate that standard
#: error, for the third and the fourth differences: measured on 300 runs of
#: 6000 samples of white noise (relative spreads 1.94 % and 2.06 %).
OVERLAP_3, OVERLAP_4 = 1.82, 1.93
#: How far σ₃/σ₂ may stray from 1 for the differences to count as white noise,
#: in multiples of its own statistical uncertainty (and never tighter than 5 %).
AGREEMENT_SIGMAS = 4.0


@dataclass(frozen=True)
class NoiseLevel:
    """The velocity noise of a log, per joint.

    sigma: the estimate of the noise's standard deviation, rad/s (or m/s),
      from the third differences.
    sigma_check: the same from the fourth differences, for the check.
    uncertainty: the relative standard error of sigma from the sample size.
    white: per joint, whether the two estimates agree within the tolerance:
      then sigma is a measurement; otherwise it is an upper bound (motion
      left in the differences) or a rough estimate (noise not white).
    samples: the number of velocity samples per joint.
    """

    sigma: np.ndarray
    sigma_check: np.ndarray
    uncertainty: float
    white: np.ndarray
    samples: int

    @classmethod
    def given(cls, sigma: np.ndarray, samples: int) -> NoiseLevel:
        """A noise level stated by the user rather than measured."""
        s = np.asarray(sigma, dtype=float)
        return cls(s, s, 0.0, np.ones(s.shape, dtype=bool), samples)

    def verdict(self, joint: int) -> str:
        """How sure the estimate for `joint` (0-based) is, in words."""
        s3, s4 = self.sigma[joint], self.sigma_check[joint]
        if self.uncertainty == 0.0:
            return "as given"
        if s3 == 0:
            return "none seen: the velocity's differences are mostly exactly 0 (quantized)"
        if self.white[joint]:
            return f"white noise, ±{100 * self.uncertainty:.1f} % (sample size)"
        if s4 < s3:
            return "an upper bound: the motion (or a filter) is still in the differences"
        return "rough: the noise is not white (quantized, aliased or spiky)"

    def __str__(self) -> str:
        lines = [f"velocity noise over {self.samples} samples:"]
        for i, s in enumerate(self.sigma):
            lines.append(f"  joint {i + 1}: σ = {s:.3g}  ({self.verdict(i)})")
        return "\n".join(lines)


def _robust_sigma(x: np.ndarray, gain: float) -> np.ndarray:
    """σ of the white noise behind x (T, n), the noise's m-th differences, by
    the median absolute deviation."""
    centred = np.abs(x - np.median(x, axis=0))
    return MAD_SCALE * np.median(centred, axis=0) / math.sqrt(gain)


def noise_level(dtheta: np.ndarray) -> NoiseLevel:
    """The velocity noise of a time-first (T, n) array of measured
    velocities sampled at a steady rate (T ≥ 16), from the data alone; see
    the module's documentation for the method and what `white` means."""
    w = np.asarray(dtheta, dtype=float)
    if w.ndim == 1:
        w = w[:, None]
    if w.ndim != 2:
        raise ValueError(f"dtheta must be a (T, n) array, got shape {w.shape}")
    if w.shape[0] < 16:
        raise ValueError(f"dtheta has {w.shape[0]} rows: at least 16 are needed")
    if not np.all(np.isfinite(w)):
        row, col = np.argwhere(~np.isfinite(w))[0]
        raise ValueError(f"dtheta[{row}, {col}] = {w[row, col]} is not finite")
    s3 = _robust_sigma(np.diff(w, n=3, axis=0), GAIN_3)
    s4 = _robust_sigma(np.diff(w, n=4, axis=0), GAIN_4)
    t = w.shape[0]
    base = math.sqrt(MAD_VARIANCE / (2 * t))
    uncertainty = OVERLAP_3 * base
    # The two estimates share their noise; their ratio spreads by at most the
    # two spreads added in quadrature.
    tolerance = max(AGREEMENT_SIGMAS * math.hypot(uncertainty, OVERLAP_4 * base), 0.05)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(s3 > 0, s4 / s3, 1.0)
    # No spread at all is no white noise (a clean or coarsely quantized log).
    white = (np.abs(ratio - 1.0) <= tolerance) & (s3 > 0)
    return NoiseLevel(sigma=s3, sigma_check=s4, uncertainty=uncertainty, white=white, samples=t)
