//! Numerical building blocks, internal to the crate: small-matrix
//! exponentials and spectra, and bracketing.

pub(crate) mod bisect;
pub(crate) mod matrix_exp;
pub(crate) mod symmetric_eigen;
