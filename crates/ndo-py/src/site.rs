//! Where `SerialArm.jacobian` and `SerialArm.wrench` are taken: a body (an
//! index, or a URDF link name resolved to its body and the link's fixed
//! frame in it), a point in that frame and the axes of the result.

use ndo_core::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use ndo_core::{Axes, Transform};
use ndo_urdf::UrdfChain;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

use crate::convert::{describe, finite_vector};
use crate::errors::{input, parameter};

/// A point fixed to a body and the axes to express a twist or wrench in.
#[derive(Debug, Clone, Copy)]
pub struct Site {
    /// The body, 0-based.
    pub body: usize,
    /// The point in the body's frame, m.
    pub point: Vector3<f64>,
    /// The axes the core computes in.
    pub axes: Axes,
    /// For `frame="body"` with a link name: the link's orientation in its
    /// body's frame, by whose transpose the core's body-axes results are
    /// turned into the link's axes (a link merged by a fixed joint may be
    /// turned relative to its body).
    pub link_turn: Option<Matrix3<f64>>,
}

impl Site {
    /// Reads `body`, `point` (in the frame of the body or link named; the
    /// origin if None) and `frame` ("world" or "body"); names are looked up
    /// in `chain`'s links.
    pub fn read(
        body: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
        frame: &str,
        dof: usize,
        chain: Option<&UrdfChain>,
    ) -> PyResult<Self> {
        let axes = match frame {
            "world" => Axes::World,
            "body" => Axes::Body,
            other => {
                return Err(parameter(
                    "frame",
                    format!("frame = {other:?} is invalid: expected \"world\" or \"body\""),
                ));
            }
        };
        let (index, link) = body_of(body, dof, chain)?;
        let given = match point.filter(|p| !p.is_none()) {
            None => Vector3::zeros(),
            Some(p) => finite_vector::<3>(p, "point")?,
        };
        let point = link.map_or(given, |frame| frame.transform_point(&given));
        let link_turn = match (axes, link) {
            (Axes::Body, Some(frame)) if *frame.rotation() != Matrix3::identity() => {
                Some(*frame.rotation())
            }
            _ => None,
        };
        Ok(Self {
            body: index,
            point,
            axes,
            link_turn,
        })
    }

    /// A 6 × N Jacobian in the link's axes if one was named, pushed row by
    /// row.
    pub fn push_jacobian<const N: usize>(&self, j: &SMatrix<f64, 6, N>, out: &mut Vec<f64>) {
        let j = match self.link_turn {
            None => *j,
            Some(r) => {
                let mut turned = *j;
                turned
                    .fixed_rows_mut::<3>(0)
                    .copy_from(&(r.transpose() * j.fixed_rows::<3>(0)));
                turned
                    .fixed_rows_mut::<3>(3)
                    .copy_from(&(r.transpose() * j.fixed_rows::<3>(3)));
                turned
            }
        };
        for r in 0..6 {
            out.extend(j.row(r).iter().copied());
        }
    }

    /// A wrench [f; m] in the link's axes if one was named.
    pub fn push_wrench(&self, f: &SVector<f64, 6>, out: &mut Vec<f64>) {
        let f = match self.link_turn {
            None => *f,
            Some(r) => {
                let force = r.tr_mul(&f.fixed_rows::<3>(0));
                let moment = r.tr_mul(&f.fixed_rows::<3>(3));
                SVector::<f64, 6>::new(
                    force[0], force[1], force[2], moment[0], moment[1], moment[2],
                )
            }
        };
        out.extend(f.iter().copied());
    }
}

/// The body index of `body`, and the frame of the link it names in that
/// body (None for an index, which means the body's own frame).
fn body_of(
    body: &Bound<'_, PyAny>,
    dof: usize,
    chain: Option<&UrdfChain>,
) -> PyResult<(usize, Option<Transform<f64>>)> {
    if body.is_instance_of::<PyString>() {
        let name: String = body.extract()?;
        let Some(chain) = chain else {
            return Err(parameter(
                "body",
                format!(
                    "body = {name:?}: names need an arm read from URDF; give the body's index \
                     (0 to {})",
                    dof - 1
                ),
            ));
        };
        for (i, (links, frames)) in chain.body_links.iter().zip(&chain.link_frames).enumerate() {
            if let Some(k) = links.iter().position(|l| *l == name) {
                return Ok((i, Some(frames[k])));
            }
        }
        let known: Vec<&str> = chain
            .body_links
            .iter()
            .flatten()
            .map(String::as_str)
            .collect();
        return Err(parameter(
            "body",
            format!(
                "body = {name:?} is not a link of the chain's bodies: expected one of {}",
                known.join(", ")
            ),
        ));
    }
    let index = if body.is_instance_of::<PyBool>() {
        None
    } else {
        body.extract::<i64>().ok()
    };
    match index {
        Some(i) if (0..dof as i64).contains(&i) => Ok((i as usize, None)),
        Some(i) => Err(parameter(
            "body",
            format!(
                "body = {i} is invalid: the arm has {dof} bodies, 0 to {}",
                dof - 1
            ),
        )),
        None => Err(input(
            "body",
            format!(
                "body must be a body index or a URDF link name, got {}",
                describe(body)
            ),
        )),
    }
}
