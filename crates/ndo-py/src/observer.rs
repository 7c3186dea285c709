//! `ndo.Observer` and `ndo.Certificate`.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Certificate, FaultPolicy, Guard, Health, LogRow, Method, TwoLinkObserver};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arm::PyTwoLinkArm;
use crate::convert::{array1, readonly2, rows2, vec2, vec2_or};
use crate::errors::{input, parameter, to_py};

/// Parses a method name, naming the argument on failure.
pub fn method(name: &str) -> PyResult<Method> {
    name.parse::<Method>().map_err(|_| {
        parameter(format!(
            "method = {name:?} is invalid: expected one of \"foh\", \"zoh\", \"rk4\", \"euler\""
        ))
    })
}

/// The paper's nonlinear disturbance observer on a two-link arm.
#[pyclass(name = "Observer", module = "ndo._ndo")]
#[derive(Clone)]
pub struct PyObserver {
    pub inner: TwoLinkObserver<f64>,
    pub c: f64,
}

/// An optional pair argument as a vector.
fn optional_pair(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vector2<f64>>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        Some(o) => vec2(o, name).map(Some),
    }
}

/// The health record's counters, as pickled: accepted, rejected, held,
/// uncertified, saturated, max λh.
type HealthState = (u64, u64, u64, u64, u64, f64);
/// The observer's state, as pickled: estimate, last (θ, θ̇) if any, health.
type ObserverPickle = ((f64, f64), Option<((f64, f64), (f64, f64))>, HealthState);

#[pymethods]
impl PyObserver {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (
        arm, c, dt, method="foh", d0=None, *, dtheta_max=None, u_max=None, dt_ratio_max=None,
        certified_dtheta2_max=None, saturation=None, on_fault="raise"
    ))]
    fn new(
        arm: &Bound<'_, PyTwoLinkArm>,
        c: f64,
        dt: f64,
        method: &str,
        d0: Option<&Bound<'_, PyAny>>,
        dtheta_max: Option<&Bound<'_, PyAny>>,
        u_max: Option<&Bound<'_, PyAny>>,
        dt_ratio_max: Option<f64>,
        certified_dtheta2_max: Option<f64>,
        saturation: Option<&Bound<'_, PyAny>>,
        on_fault: &str,
    ) -> PyResult<Self> {
        let m = self::method(method)?;
        let d0 = vec2_or(d0, "d0", Vector2::zeros())?;
        let policy = match on_fault {
            "raise" => FaultPolicy::Reject,
            "hold" => FaultPolicy::Hold,
            other => {
                return Err(parameter(format!(
                    "on_fault = {other:?} is invalid: expected \"raise\" or \"hold\""
                )));
            }
        };
        let guard = Guard {
            dtheta_max: optional_pair(dtheta_max, "dtheta_max")?,
            u_max: optional_pair(u_max, "u_max")?,
            dt_ratio_max,
            certified_dtheta_max: certified_dtheta2_max.map(|w| Vector2::new(f64::INFINITY, w)),
            saturation: optional_pair(saturation, "saturation")?,
            policy,
        };
        let inner = TwoLinkObserver::paper(arm.get().inner, c, dt, m)
            .and_then(|o| o.with_initial_estimate(d0))
            .and_then(|o| o.with_guard(guard))
            .map_err(to_py)?;
        Ok(Self { inner, c })
    }

    /// What the observer has seen so far.
    #[getter]
    fn health(&self) -> PyHealth {
        PyHealth {
            inner: self.inner.health(),
        }
    }

    /// Starts a new health record.
    fn reset_health(&mut self) {
        self.inner.reset_health();
    }

    /// How the guard treats a rejected sample: "raise" or "hold".
    #[getter]
    fn on_fault(&self) -> &'static str {
        match self.inner.guard().policy {
            FaultPolicy::Reject => "raise",
            FaultPolicy::Hold => "hold",
        }
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickles as (constructor, its arguments, the state).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let o = &this.inner;
        let g = o.guard();
        let pair = |v: Option<Vector2<f64>>| v.map(|v| (v[0], v[1]));
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtheta_max", pair(g.dtheta_max))?;
        kwargs.set_item("u_max", pair(g.u_max))?;
        kwargs.set_item("dt_ratio_max", g.dt_ratio_max)?;
        kwargs.set_item(
            "certified_dtheta2_max",
            g.certified_dtheta_max.map(|v| v[1]),
        )?;
        kwargs.set_item("saturation", pair(g.saturation))?;
        kwargs.set_item("on_fault", this.on_fault())?;
        let d0 = o.initial_estimate();
        let args = (
            PyTwoLinkArm { inner: *o.arm() },
            this.c,
            o.sample_time(),
            o.method().name(),
            (d0[0], d0[1]),
        );
        let state = o.state();
        let e = state.estimate();
        let last = state
            .last_sample()
            .map(|(th, w)| ((th[0], th[1]), (w[0], w[1])));
        let h = o.health();
        let pickled: ObserverPickle = (
            (e[0], e[1]),
            last,
            (
                h.accepted,
                h.rejected,
                h.held,
                h.uncertified,
                h.saturated,
                h.max_lambda_h,
            ),
        );
        let rebuild = py.import("ndo._ndo")?.getattr("_rebuild_observer")?;
        PyTuple::new(
            py,
            [
                rebuild.into_any(),
                (slf.get_type(), args, kwargs).into_pyobject(py)?.into_any(),
                pickled.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __setstate__(&mut self, state: ObserverPickle) -> PyResult<()> {
        let (e, last, h) = state;
        let last = last.map(|(th, w)| (Vector2::new(th.0, th.1), Vector2::new(w.0, w.1)));
        let restored = self
            .inner
            .state_from_parts(Vector2::new(e.0, e.1), last)
            .map_err(to_py)?;
        self.inner.restore(restored);
        self.inner.set_health(Health {
            accepted: h.0,
            rejected: h.1,
            held: h.2,
            uncertified: h.3,
            saturated: h.4,
            max_lambda_h: h.5,
            last_fault: None,
        });
        Ok(())
    }

    /// One step, d̂_k = step(θ_k, θ̇_k, u_{k−1}); returns d̂_k as a tuple.
    fn step(
        &mut self,
        theta: &Bound<'_, PyAny>,
        dtheta: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
    ) -> PyResult<(f64, f64)> {
        let th = vec2(theta, "theta")?;
        let w = vec2(dtheta, "dtheta")?;
        let u = vec2(u, "u")?;
        let d = self.inner.step(th, w, u).map_err(to_py)?;
        Ok((d[0], d[1]))
    }

    /// One step over a period of length `dt` (irregular sampling).
    fn step_dt(
        &mut self,
        theta: &Bound<'_, PyAny>,
        dtheta: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<(f64, f64)> {
        let th = vec2(theta, "theta")?;
        let w = vec2(dtheta, "dtheta")?;
        let u = vec2(u, "u")?;
        let d = self.inner.step_dt(th, w, u, dt).map_err(to_py)?;
        Ok((d[0], d[1]))
    }

    /// The current estimate d̂, shape (2,).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.estimate())
    }

    /// Forgets the past; restarts from `d0`, or the initial estimate.
    #[pyo3(signature = (d0=None))]
    fn reset(&mut self, d0: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        match d0.filter(|o| !o.is_none()) {
            None => {
                self.inner.reset();
                Ok(())
            }
            Some(d0) => self.inner.reset_to(vec2(d0, "d0")?).map_err(to_py),
        }
    }

    /// Runs over a time-first log; see the stub for the row convention.
    #[pyo3(signature = (theta, dtheta, u, dt=None, u0=None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: Option<&Bound<'py, PyAny>>,
        u0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let u_before = vec2_or(u0, "u0", Vector2::zeros())?;
        let theta = readonly2(theta, "theta")?;
        let dtheta = readonly2(dtheta, "dtheta")?;
        let u = readonly2(u, "u")?;
        let n = rows2(&theta, "theta")?;
        for (arr, name) in [(&dtheta, "dtheta"), (&u, "u")] {
            let m = rows2(arr, name)?;
            if m != n {
                return Err(input(format!("{name} has {m} rows but theta has {n}")));
            }
        }
        let dt: Option<PyReadonlyArray1<'py, f64>> = match dt.filter(|o| !o.is_none()) {
            None => None,
            Some(obj) => {
                let a = obj
                    .extract::<PyReadonlyArray1<'py, f64>>()
                    .map_err(|_| input("dt must be a 1-D float64 array of length N".to_owned()))?;
                if a.len() != n {
                    return Err(input(format!(
                        "dt has {} entries but theta has {n} rows",
                        a.len()
                    )));
                }
                Some(a)
            }
        };
        let (th, w, uu) = (theta.as_array(), dtheta.as_array(), u.as_array());
        let dts = dt.as_ref().map(|a| a.as_array());
        let observer = &mut self.inner;
        let result = py.detach(|| {
            let mut out = Array2::<f64>::zeros((n, 2));
            observer
                .run_log(
                    n,
                    u_before,
                    |k| LogRow {
                        theta: Vector2::new(th[(k, 0)], th[(k, 1)]),
                        dtheta: Vector2::new(w[(k, 0)], w[(k, 1)]),
                        u: Vector2::new(uu[(k, 0)], uu[(k, 1)]),
                        dt: dts.as_ref().filter(|_| k > 0).map(|d| d[k]),
                    },
                    |k, d| {
                        out[(k, 0)] = d[0];
                        out[(k, 1)] = d[1];
                    },
                )
                .map(|()| out)
        });
        match result {
            Ok(out) => Ok(out.into_pyarray(py)),
            Err(e) => Err(row_error(e)),
        }
    }

    /// The certificate of this observer's gain for |θ̇2| ≤ dtheta2_max.
    fn certificate(&self, dtheta2_max: f64) -> PyResult<PyCertificate> {
        Certificate::new(self.inner.arm(), self.c, dtheta2_max)
            .map(|inner| PyCertificate { inner })
            .map_err(to_py)
    }

    #[getter]
    fn c(&self) -> f64 {
        self.c
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.sample_time()
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().name()
    }

    #[getter]
    fn arm(&self) -> PyTwoLinkArm {
        PyTwoLinkArm {
            inner: *self.inner.arm(),
        }
    }

    /// Largest stable sample time of the method at this gain, or None.
    #[getter]
    fn max_stable_dt(&self) -> Option<f64> {
        self.inner.max_stable_sample_time()
    }

    /// Largest |λ(L(θ))| over the arm's configurations, 1/s.
    #[getter]
    fn max_error_gain_eigenvalue(&self) -> f64 {
        self.inner.max_error_gain_eigenvalue()
    }

    fn __repr__(&self) -> String {
        format!(
            "Observer(arm={}, c={:?}, dt={:?}, method={:?})",
            self.arm().repr(),
            self.c,
            self.dt(),
            self.method()
        )
    }
}

/// Unpickling: calls the class with its arguments and keywords.
#[pyfunction]
pub fn _rebuild_observer<'py>(
    cls: &Bound<'py, PyAny>,
    args: &Bound<'py, PyTuple>,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    cls.call(args, Some(kwargs))
}

/// The health record of an observer.
#[pyclass(name = "Health", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PyHealth {
    inner: Health<f64>,
}

#[pymethods]
impl PyHealth {
    /// Samples accepted.
    #[getter]
    fn accepted(&self) -> u64 {
        self.inner.accepted
    }
    /// Samples rejected (raised or held).
    #[getter]
    fn rejected(&self) -> u64 {
        self.inner.rejected
    }
    /// Rejected samples that were held (on_fault="hold").
    #[getter]
    fn held(&self) -> u64 {
        self.inner.held
    }
    /// Accepted samples beyond the certified |θ̇2|.
    #[getter]
    fn uncertified(&self) -> u64 {
        self.inner.uncertified
    }
    /// Accepted samples whose estimate was clamped.
    #[getter]
    fn saturated(&self) -> u64 {
        self.inner.saturated
    }
    /// The largest λ(L(θ))·h over the accepted updates.
    #[getter]
    fn max_lambda_h(&self) -> f64 {
        self.inner.max_lambda_h
    }
    /// The last rejection's message, or None.
    #[getter]
    fn last_fault(&self) -> Option<String> {
        self.inner.last_fault.map(|e| e.to_string())
    }

    fn __repr__(&self) -> String {
        let h = &self.inner;
        format!(
            "Health(accepted={}, rejected={}, held={}, uncertified={}, saturated={}, \
             max_lambda_h={:?}, last_fault={:?})",
            h.accepted,
            h.rejected,
            h.held,
            h.uncertified,
            h.saturated,
            h.max_lambda_h,
            h.last_fault.map(|e| e.to_string())
        )
    }
}

/// A row error as an InputError naming the row.
fn row_error(e: ndo_core::RowError) -> PyErr {
    let base = to_py(e.error);
    Python::attach(|py| {
        let msg = format!("row {}: {}", e.row, base.value(py));
        PyErr::from_type(base.get_type(py), msg)
    })
}

/// What the paper's Lyapunov analysis guarantees (eqs. 17, 23–29).
#[pyclass(name = "Certificate", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PyCertificate {
    pub inner: Certificate<f64>,
}

#[pymethods]
impl PyCertificate {
    /// The gain examined.
    #[getter]
    fn c(&self) -> f64 {
        self.inner.c
    }
    /// The velocity bound θ̇2m, rad/s.
    #[getter]
    fn dtheta2_max(&self) -> f64 {
        self.inner.dtheta2_max
    }
    /// |x| θ̇2m: c must exceed it (17).
    #[getter]
    fn c_min(&self) -> f64 {
        self.inner.c_min
    }
    /// q1 = c − |x| θ̇2m (27).
    #[getter]
    fn q1(&self) -> f64 {
        self.inner.q1
    }
    /// q2 = max λmax(J̄).
    #[getter]
    fn q2(&self) -> f64 {
        self.inner.q2
    }
    /// q3 = min λmin(J̄).
    #[getter]
    fn q3(&self) -> f64 {
        self.inner.q3
    }
    /// Guaranteed decay rate of V, q1/q2 (29), 1/s; 0 if not certified.
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.lyapunov_rate()
    }
    /// Guaranteed decay rate of ‖e‖, q1/(2 q2), 1/s; 0 if not certified.
    #[getter]
    fn error_rate(&self) -> f64 {
        self.inner.error_rate()
    }
    /// √(q2/q3), the transient factor of the ‖e‖ bound.
    #[getter]
    fn error_overshoot(&self) -> f64 {
        self.inner.error_overshoot()
    }
    /// Whether c > |x| θ̇2m.
    #[getter]
    fn holds(&self) -> bool {
        self.inner.holds
    }
    /// Bound on ‖e(t)‖ after a start at ‖e(0)‖ = e0.
    fn error_bound(&self, e0: f64, t: f64) -> f64 {
        self.inner.error_bound(e0, t)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Certificate(c={:?}, dtheta2_max={:?}, c_min={:?}, q1={:?}, q2={:?}, q3={:?}, rate={:?}, holds={})",
            c.c,
            c.dtheta2_max,
            c.c_min,
            c.q1,
            c.q2,
            c.q3,
            c.lyapunov_rate(),
            if c.holds { "True" } else { "False" }
        )
    }
}
