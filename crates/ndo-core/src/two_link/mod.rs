//! What only the paper's arm has: its model (eq. 15) and its stability
//! certificate (eqs. 17, 23–29).

mod arm;
mod certificate;
mod regressor;

pub use arm::{LinkParameters, TwoLinkArm};
pub use certificate::{Certificate, design_gain, lyapunov, lyapunov_rate, lyapunov_rate_matrix};
