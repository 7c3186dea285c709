//! The Halton low-discrepancy sequence, for deterministic sampling of boxes.

/// The n-th prime, 0-based (2, 3, 5, 7, …), by trial division: the bases of
/// the Halton sequence, one per dimension.
pub(crate) fn nth_prime(n: usize) -> u64 {
    let mut count = 0;
    let mut candidate = 1u64;
    loop {
        candidate += 1;
        let mut d = 2;
        let mut prime = true;
        while d * d <= candidate {
            if candidate.is_multiple_of(d) {
                prime = false;
                break;
            }
            d += 1;
        }
        if prime {
            if count == n {
                return candidate;
            }
            count += 1;
        }
    }
}

/// The radical inverse of k in base b, in [0, 1): k's base-b digits
/// mirrored about the point, Σ d_j b^(−j−1) for k = Σ d_j b^j. The Halton
/// point k in D dimensions is (φ_2(k), φ_3(k), φ_5(k), …).
pub(crate) fn radical_inverse(mut k: u64, base: u64) -> f64 {
    let b = base as f64;
    let mut scale = 1.0 / b;
    let mut x = 0.0;
    while k > 0 {
        x += (k % base) as f64 * scale;
        k /= base;
        scale /= b;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primes_and_radical_inverses() {
        let p: [u64; 6] = core::array::from_fn(nth_prime);
        assert_eq!(p, [2, 3, 5, 7, 11, 13]);
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(6, 2), 0.375); // 110₂ → 0.011₂
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15); // 12₃ → 0.21₃
    }
}
