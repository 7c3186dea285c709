//! A `SerialArm` read from URDF: the text and the choices it was read with
//! (so that a pickled arm is rebuilt bit for bit), the chain ndo-urdf made of
//! it, and the conversion of the caller's armature and gravity.

use ndo_core::SerialArm;
use ndo_core::nalgebra::{SVector, Vector3};
use ndo_urdf::UrdfChain;

use crate::dispatch::SerialBuilder;
use crate::errors::NdoResult;

/// The text, base and tip a URDF arm was read with, and the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfSource {
    pub text: String,
    pub base: Option<String>,
    pub tip: Option<String>,
    pub chain: UrdfChain,
}

impl UrdfSource {
    /// Reads `text` and picks the chain between `base` and `tip`.
    pub fn read(text: String, base: Option<String>, tip: Option<String>) -> NdoResult<Self> {
        let chain = ndo_urdf::from_str(&text, base.as_deref(), tip.as_deref())?;
        Ok(Self {
            text,
            base,
            tip,
            chain,
        })
    }
}

/// The chain with the caller's gravity and armature, for `AnyArm::serial`.
pub struct UrdfBuild<'a> {
    pub chain: &'a UrdfChain,
    pub gravity: [f64; 3],
    pub armature: &'a [f64],
}

impl SerialBuilder for UrdfBuild<'_> {
    fn build<const N: usize>(&self) -> NdoResult<SerialArm<f64, N>> {
        if self.armature.len() != N {
            return Err(crate::errors::parameter(
                "armature",
                format!(
                    "armature has {} entries for {N} joints",
                    self.armature.len()
                ),
            )
            .into());
        }
        Ok(self.chain.to_arm::<N>(
            Vector3::from(self.gravity),
            SVector::from_column_slice(self.armature),
        )?)
    }
}
