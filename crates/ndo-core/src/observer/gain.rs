//! The observer gain matrix Y.

use nalgebra::SMatrix;

use crate::Scalar;
use crate::error::{Error, require_each, require_positive};

/// The observer gain Y, with p(θ̇) = Y θ̇ and L(θ) = Y J(θ)⁻¹ (eqs. 10, 16, 19).
///
/// Any invertible Y gives an observer; with W = Y⁻¹ and V = eᵀ Wᵀ J W e,
/// V̇ = −eᵀ (W + Wᵀ − Wᵀ J̇ W) e (docs/theory.md §4). Construction requires
/// Y + Yᵀ positive definite, which makes every frozen L(θ) have eigenvalues
/// with positive real part (L is similar to J^{-1/2} Y J^{-1/2}), so the
/// exact discretizations are stable for every sample time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gain<T: Scalar, const N: usize> {
    y: SMatrix<T, N, N>,
    y_inv: SMatrix<T, N, N>,
    /// c when Y = c·I exactly, so that a step scales instead of multiplying
    /// matrices.
    scale: Option<T>,
}

impl<T: Scalar, const N: usize> Gain<T, N> {
    /// A gain from its matrix Y.
    ///
    /// # Errors
    /// [`Error::InvalidGain`] if Y has a non-finite entry, is singular, or
    /// Y + Yᵀ is not positive definite.
    pub fn new(y: SMatrix<T, N, N>) -> Result<Self, Error> {
        if !y.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidGain {
                reason: "an entry is not finite",
            });
        }
        if (y + y.transpose()).cholesky().is_none() {
            return Err(Error::InvalidGain {
                reason: "Y + Yᵀ is not positive definite",
            });
        }
        // Y + Yᵀ > 0 already excludes a singular Y; inversion can still fail
        // numerically for a badly scaled one.
        let y_inv = y.try_inverse().ok_or(Error::InvalidGain {
            reason: "Y is singular",
        })?;
        if !y_inv.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidGain {
                reason: "Y is numerically singular",
            });
        }
        let c = y[(0, 0)];
        if y == SMatrix::<T, N, N>::identity() * c && (T::one() / c).is_finite() {
            return Self::scaled_identity(c);
        }
        Ok(Self {
            y,
            y_inv,
            scale: None,
        })
    }

    /// The paper's design generalised to N joints: Y = c times the
    /// lower-triangular matrix of ones, so that p_i = c (θ̇1 + … + θ̇i) is c
    /// times the absolute velocity of link i. For two joints this is
    /// Y = c `[[1, 0], [1, 1]]` (eq. 16).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `c` not finite and > 0.
    pub fn paper(c: T) -> Result<Self, Error> {
        let c = require_positive("c", c)?;
        let y = SMatrix::from_fn(|i, j| if j <= i { c } else { T::zero() });
        // Its inverse is (1/c) times the bidiagonal difference matrix.
        let y_inv: SMatrix<T, N, N> = SMatrix::from_fn(|i, j| {
            if i == j {
                T::one() / c
            } else if j + 1 == i {
                -T::one() / c
            } else {
                T::zero()
            }
        });
        if !y_inv.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "c",
                index: None,
                value: c.to_f64(),
                requirement: "must be large enough that 1/c is finite",
            });
        }
        Ok(Self {
            y,
            y_inv,
            scale: None,
        })
    }

    /// Y = c·I: the default for arms other than the paper's two-link one,
    /// which decouples the joints' estimates (each joint's velocity noise
    /// enters only its own estimate).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `c` not finite and > 0, or so small
    /// that 1/c is not finite.
    pub fn scaled_identity(c: T) -> Result<Self, Error> {
        let c = require_positive("c", c)?;
        let inv = T::one() / c;
        if !inv.is_finite() {
            return Err(Error::InvalidParameter {
                name: "c",
                index: None,
                value: c.to_f64(),
                requirement: "must be large enough that 1/c is finite",
            });
        }
        Ok(Self {
            y: SMatrix::identity() * c,
            y_inv: SMatrix::identity() * inv,
            scale: Some(c),
        })
    }

    /// Y = diag(c_1 … c_N): joint i's estimate from joint i's velocity only,
    /// at its own gain.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"c"` and the joint for a c_i not
    /// finite and > 0, or so small that 1/c_i is not finite.
    pub fn diagonal(c: nalgebra::SVector<T, N>) -> Result<Self, Error> {
        require_each("c", &c, require_positive)?;
        let inv = c.map(|x| T::one() / x);
        if let Some(i) = inv.iter().position(|x| !x.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "c",
                index: Some(i),
                value: c[i].to_f64(),
                requirement: "must be large enough that 1/c is finite",
            });
        }
        let first = c[0];
        if c.iter().all(|&x| x == first) {
            return Self::scaled_identity(first);
        }
        Ok(Self {
            y: SMatrix::from_diagonal(&c),
            y_inv: SMatrix::from_diagonal(&inv),
            scale: None,
        })
    }

    /// Y.
    pub fn matrix(&self) -> &SMatrix<T, N, N> {
        &self.y
    }

    /// Y⁻¹.
    pub fn inverse(&self) -> &SMatrix<T, N, N> {
        &self.y_inv
    }

    /// c if Y = c·I (made by [`Gain::scaled_identity`], or by [`Gain::new`]
    /// from exactly such a matrix), else `None`.
    pub fn scale(&self) -> Option<T> {
        self.scale
    }

    /// The error for a gain so large that an ordinary sample overflows.
    pub(crate) fn too_large(&self) -> Error {
        let largest = self
            .y
            .iter()
            .fold(T::zero(), |m, v| if v.abs() > m { v.abs() } else { m });
        Error::InvalidParameter {
            name: "gain",
            index: None,
            value: largest.to_f64(),
            requirement: "too large for this sample time: an ordinary sample (1 rad/s) \
                          would overflow the estimate",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn knows_when_it_is_a_scaled_identity() {
        assert_eq!(
            Gain::<f64, 3>::scaled_identity(4.0).unwrap().scale(),
            Some(4.0)
        );
        let y = Matrix3::identity() * 2.5;
        let g = Gain::new(y).unwrap();
        assert_eq!(g.scale(), Some(2.5));
        assert_eq!(*g.inverse(), Matrix3::identity() * 0.4);
        assert_eq!(Gain::<f64, 3>::paper(4.0).unwrap().scale(), None);
        let mut y = Matrix3::identity() * 2.5;
        y[(2, 2)] = 2.6;
        assert_eq!(Gain::new(y).unwrap().scale(), None);
        y[(2, 2)] = 2.5;
        y[(0, 1)] = 1e-300;
        assert_eq!(Gain::new(y).unwrap().scale(), None);
    }

    #[test]
    fn a_diagonal_gain_checks_each_entry_and_inverts_exactly() {
        use nalgebra::Vector3;
        let g = Gain::diagonal(Vector3::new(2.0, 4.0, 8.0)).unwrap();
        assert_eq!(
            *g.matrix(),
            Matrix3::from_diagonal(&Vector3::new(2.0, 4.0, 8.0))
        );
        assert_eq!(
            *g.inverse(),
            Matrix3::from_diagonal(&Vector3::new(0.5, 0.25, 0.125))
        );
        assert_eq!(g.scale(), None);
        assert_eq!(
            Gain::diagonal(Vector3::repeat(3.0)).unwrap().scale(),
            Some(3.0)
        );
        match Gain::diagonal(Vector3::new(2.0, f64::NAN, 8.0)) {
            Err(Error::InvalidParameter {
                name: "c",
                index: Some(1),
                ..
            }) => {}
            other => panic!("{other:?}"),
        }
        match Gain::diagonal(Vector3::new(2.0, 1e-320, 8.0)) {
            Err(Error::InvalidParameter {
                name: "c",
                index: Some(1),
                ..
            }) => {}
            other => panic!("{other:?}"),
        }
    }
}
