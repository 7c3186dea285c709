//! Merging the links of one body: mass, centre of mass and inertia about the
//! centre of mass, by the parallel-axis theorem (docs/urdf.md).

use ndo_core::nalgebra::{Matrix3, Vector3};
use ndo_core::{Body, Transform};

use crate::document::Inertial;
use crate::error::{Element, UrdfError};

/// One link of a body: its frame in the body's frame and its `<inertial>`.
#[derive(Debug, Clone)]
pub(crate) struct MassPart {
    pub(crate) link: String,
    pub(crate) pose: Transform<f64>,
    pub(crate) inertial: Option<Inertial>,
}

/// The body made of `parts`, in the body's frame:
///
/// ```text
/// m = Σ mᵢ,   c = Σ mᵢ cᵢ / m,
/// I_c = Σ [ Rᵢ Iᵢ Rᵢᵀ + mᵢ (|cᵢ − c|² 1 − (cᵢ − c)(cᵢ − c)ᵀ) ]
/// ```
///
/// with cᵢ each link's centre of mass and Rᵢ its inertial frame's
/// orientation, both in the body frame. A body of zero mass has c = 0.
pub(crate) fn combine(parts: &[MassPart]) -> Body<f64> {
    let placed: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = parts
        .iter()
        .filter_map(|p| {
            let inertial = p.inertial.as_ref()?;
            let frame = p.pose * inertial.origin;
            let r = frame.rotation();
            Some((
                inertial.mass,
                *frame.translation(),
                r * inertial.inertia * r.transpose(),
            ))
        })
        .collect();
    let mass: f64 = placed.iter().map(|(m, ..)| m).sum();
    let com = if mass > 0.0 {
        placed
            .iter()
            .fold(Vector3::zeros(), |acc, (m, c, _)| acc + c * *m)
            / mass
    } else {
        Vector3::zeros()
    };
    let inertia = placed.iter().fold(Matrix3::zeros(), |acc, (m, c, i)| {
        let d = c - com;
        acc + i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
    });
    // Exactly symmetric, as one link's tensor is.
    let inertia = (inertia + inertia.transpose()) * 0.5;
    Body::new(mass, com, inertia)
}

/// Checks a link's inertia: positive semi-definite, the triangle inequality
/// of its principal moments, and zero when the mass is zero.
pub(crate) fn check_link_inertia(link: &Element, inertial: &Inertial) -> Result<(), UrdfError> {
    let i = &inertial.inertia;
    let scale = i.amax();
    let fail = |problem: String| UrdfError::Inertia {
        link: link.clone(),
        problem,
    };
    if inertial.mass == 0.0 {
        if scale > 0.0 {
            return Err(fail(
                "is not zero though the mass is: a body without mass has no inertia".to_owned(),
            ));
        }
        return Ok(());
    }
    let mut moments = i.symmetric_eigenvalues();
    moments
        .as_mut_slice()
        .sort_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
    // Rounding in a file's six digits, not a mistyped tensor.
    let tolerance = 1e-9 * scale;
    if moments[0] < -tolerance {
        return Err(fail(format!(
            "is not positive semi-definite: its smallest principal moment is {:e} kg·m²",
            moments[0]
        )));
    }
    if moments[0] + moments[1] < moments[2] - tolerance {
        return Err(fail(format!(
            "violates the triangle inequality: principal moments {:e}, {:e}, {:e} kg·m² \
             (no rigid body has J1 + J2 < J3)",
            moments[0], moments[1], moments[2]
        )));
    }
    Ok(())
}
