//! Numerical building blocks, internal to the crate: small-matrix
//! exponentials and spectra, Cholesky factors, a Riccati solver,
//! bracketing, the exact discretization of integrator chains, the Halton sequence and a sin/cos pair for joint angles.

pub(crate) mod bisect;
pub(crate) mod cholesky;
pub(crate) mod exp_times_vector;
pub(crate) mod halton;
pub(crate) mod integrator_chain;
pub(crate) mod matrix_exp;

pub use matrix_exp::expm;
pub(crate) mod pade;
pub(crate) mod riccati;
pub(crate) mod sin_cos;
pub(crate) mod symmetric_eigen;
