//! Python bindings of ndo-core, as the module `ndo._ndo`.
//!
//! This crate only converts values, releases the GIL around long work and
//! maps errors to Python exceptions; every model equation lives in ndo-core.

mod arm;
mod base_arm;
mod certificate;
mod contact;
mod convert;
mod dispatch;
mod errors;
mod expm;
mod filter;
mod friction;
mod health;
mod heap;
mod lyapunov;
mod metrics;
mod observer;
mod region_certificate;
mod regressor;
mod serial_arm;
mod sim;
mod site;
mod urdf_source;

#[pyo3::pymodule(name = "_ndo", module = "ndo")]
mod ndo_module {
    #[pymodule_export]
    use super::arm::PyTwoLinkArm;
    #[pymodule_export]
    use super::base_arm::PyArm;
    #[pymodule_export]
    use super::certificate::{PyCertificate, certificate, stability_limit};
    #[pymodule_export]
    use super::contact::{PyContactEvent, PyContactMonitor};
    #[pymodule_export]
    use super::errors::{
        ConcurrentUseError, InputError, NdoError, ParameterError, SimulationError,
        UnstableMethodError, UrdfError,
    };
    #[pymodule_export]
    use super::expm::_expm;
    #[pymodule_export]
    use super::filter::PyVelocityFilter;
    #[pymodule_export]
    use super::friction::{PyCoulombViscous, PyRevisedFriction};
    #[pymodule_export]
    use super::health::PyHealth;
    #[pymodule_export]
    use super::heap::_heap_allocations;
    #[pymodule_export]
    use super::lyapunov::{design_gain, lyapunov, lyapunov_rate};
    #[pymodule_export]
    use super::metrics::{estimate_error, steady_state_error};
    #[pymodule_export]
    use super::observer::{_rebuild, PyObserver};
    #[pymodule_export]
    use super::region_certificate::{PyRegionCertificate, gain_for_rate, region_certificate};
    #[pymodule_export]
    use super::serial_arm::PySerialArm;
    #[pymodule_export]
    use super::sim::{PyFourier, PyLoadStep, PySimResult, PySine, PySquare, simulate};

    #[pymodule_init]
    fn init(m: &pyo3::Bound<'_, pyo3::types::PyModule>) -> pyo3::PyResult<()> {
        use pyo3::types::PyModuleMethods;
        super::errors::install_defaults(m.py())?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // One source for the names and defaults the Python layer uses.
        let methods: Vec<&str> = ndo_core::Method::ALL.iter().map(|m| m.name()).collect();
        m.add("METHODS", methods)?;
        let policies: Vec<&str> = ndo_core::FaultPolicy::ALL
            .iter()
            .map(|p| p.name())
            .collect();
        m.add("FAULT_POLICIES", policies)?;
        m.add("FILTER_KINDS", ndo_core::LowPassSpec::<f64>::KINDS.to_vec())?;
        m.add("DEFAULT_C", ndo_core::PAPER_GAIN)?;
        m.add("DEFAULT_DT", ndo_core::DEFAULT_SAMPLE_TIME)?;
        m.add("MAX_JOINTS", super::dispatch::MAX_JOINTS)
    }
}
