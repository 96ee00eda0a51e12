//! Python bindings of `drillstab`: the extension module `drillstab._drillstab`, re-exported by
//! the package `drillstab` (see `python/drillstab/__init__.pyi` for the Python signatures).
//!
//! Every computation runs with the GIL released ([`Python::detach`]); the long ones (chart,
//! map, critical, simulate and the batches) run on a worker thread while the calling thread
//! watches for Ctrl-C, which cancels the library's `Budget` and raises `KeyboardInterrupt`
//! within one unit of work (`interruptible`); library errors become
//! `ValueError` (bad input: the same message as the CLI) or `drillstab.NumericalError`.
//! Results that the library serialises (measures, stop reasons, rig groups) are handed over
//! through serde, so that new fields of the library appear in Python without changes here.

use drillstab::PhysicalParams;
use drillstab::boundary::{CrossingConfig, Direction, ModeFilter, crossings_along};
use drillstab::chart::{Axis, CellState, ChartConfig, StabilityChart, compute_chart};
use drillstab::map::{MapSpec, RigMap, Vertical, rig_map};
use drillstab::params::rig::{Lumped, RigDescription, StringModel};
use drillstab::simulate::measures::measures;
use drillstab::simulate::{SimulationConfig, simulate as run_simulation};
use drillstab::spectrum::{Spectrum, SpectrumConfig, drill_string_spectrum};
use drillstab::{AxialBoundary, Budget, DimensionlessParams, Parameter};
use num_complex::Complex64;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;
use std::path::PathBuf;

mod distributed;
pub use distributed::{DistributedMap, DistributedRoots, DistributedSimulation};

pyo3::create_exception!(
    drillstab,
    NumericalError,
    PyRuntimeError,
    "A computation did not succeed numerically (eigenvalue solver, root count, simulation)."
);

/// Library error → Python exception: bad input is `ValueError`, the rest `NumericalError`.
fn py_err(e: drillstab::Error) -> PyErr {
    match e {
        drillstab::Error::InvalidParameter { .. }
        | drillstab::Error::InvalidRange { .. }
        | drillstab::Error::InvalidSystem(_) => PyValueError::new_err(e.to_string()),
        _ => NumericalError::new_err(e.to_string()),
    }
}

/// Run `work` with the GIL released on a worker thread while this thread (Python's main
/// thread, for a script) watches for Ctrl-C every 20 ms: a `KeyboardInterrupt` cancels
/// `budget`, which the work checks between its units, and is raised once the work has
/// stopped (`Error::Cancelled`). Short work returns at once (a channel, not a poll).
fn interruptible<T: Send>(
    py: Python<'_>,
    budget: &Budget,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let (out, interrupt) = py.detach(|| {
        std::thread::scope(|scope| {
            let (send, receive) = std::sync::mpsc::channel();
            scope.spawn(move || {
                let _ = send.send(work());
            });
            let mut interrupt = None;
            loop {
                match receive.recv_timeout(std::time::Duration::from_millis(20)) {
                    Ok(out) => return (Some(out), interrupt),
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return (None, interrupt);
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            budget.cancel();
                            interrupt = Some(e);
                        }
                    }
                }
            }
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    out.ok_or_else(|| PyRuntimeError::new_err("the drillstab worker thread panicked"))
}

fn value_error(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

// ---------------------------------------------------------------------------------------------
// JSON values <-> Python objects

/// A serde_json value as a Python object (null → None, objects → dict, arrays → list).
fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)?
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?
            }
        }
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Any serialisable value as a Python object.
fn to_py<'py, T: Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &v)
}

/// A Python object (dict, list, str, int, float, bool) as a TOML value, the data model of rig
/// files (floats keep NaN and infinities, so that validation names them; None is "absent").
fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<toml::Value>> {
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(b) = obj.cast::<pyo3::types::PyBool>() {
        return Ok(Some(toml::Value::Boolean(b.is_true())));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{path}: keys must be str")))?;
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            if let Some(v) = py_to_toml(&v, &sub)? {
                t.insert(k, v);
            }
        }
        return Ok(Some(toml::Value::Table(t)));
    }
    if let Ok(s) = obj.extract::<String>() {
        return Ok(Some(toml::Value::String(s)));
    }
    if obj.cast::<pyo3::types::PyInt>().is_ok()
        && let Ok(i) = obj.extract::<i64>()
    {
        return Ok(Some(toml::Value::Integer(i)));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Some(toml::Value::Float(x)));
    }
    if let Ok(l) = obj.cast::<PyList>() {
        let items = l
            .iter()
            .enumerate()
            .map(|(i, x)| py_to_toml(&x, &format!("{path}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Some(toml::Value::Array(
            items.into_iter().flatten().collect(),
        )));
    }
    Err(PyTypeError::new_err(format!(
        "{path} must be a dict, str, number or list, got {}",
        obj.get_type().name()?
    )))
}

// ---------------------------------------------------------------------------------------------
// Points

/// A dimensionless parameter point (ERRATA §1, §7):
/// N blades, ν = ω_T/ω_A, κ = k_A/(k_A + ζsaN), c_A, c_T damping ratios,
/// Ψ = Na(W₀ − W_f)/(4πζk_T) cutting weight, Ω = Ω_rot/ω_T rotary speed.
#[pyclass(frozen, eq, from_py_object, module = "drillstab")]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Number of blades N (integer ≥ 1).
    #[pyo3(get)]
    n_blades: u32,
    /// ν = ω_T/ω_A (> 0).
    #[pyo3(get)]
    nu: f64,
    /// κ = k_A/(k_A + ζsaN) (in [0, 1]).
    #[pyo3(get)]
    kappa: f64,
    /// c_A axial damping ratio (≥ 0).
    #[pyo3(get)]
    c_axial: f64,
    /// c_T torsional damping ratio (≥ 0).
    #[pyo3(get)]
    c_torsional: f64,
    /// Ψ dimensionless cutting weight (≥ 0).
    #[pyo3(get)]
    psi: f64,
    /// Ω dimensionless rotary speed (> 0).
    #[pyo3(get)]
    omega: f64,
}

impl Point {
    fn params(&self) -> DimensionlessParams {
        DimensionlessParams {
            n_blades: self.n_blades,
            nu: self.nu,
            kappa: self.kappa,
            c_axial: self.c_axial,
            c_torsional: self.c_torsional,
            psi: self.psi,
            omega: self.omega,
        }
    }
    fn from_params(p: &DimensionlessParams) -> Self {
        Point {
            n_blades: p.n_blades,
            nu: p.nu,
            kappa: p.kappa,
            c_axial: p.c_axial,
            c_torsional: p.c_torsional,
            psi: p.psi,
            omega: p.omega,
        }
    }
}

/// The CLI's blades check (`blades must be an integer >= 1`).
fn blades(n: i64) -> PyResult<u32> {
    if n < 1 || n > i64::from(u32::MAX) {
        return Err(value_error(format!(
            "blades must be an integer >= 1, got {n}"
        )));
    }
    Ok(n as u32)
}

#[pymethods]
impl Point {
    #[new]
    #[pyo3(signature = (n_blades=4, nu=0.1, kappa=0.5, c_axial=0.05, c_torsional=0.05, psi=2.0, omega=1.0))]
    fn new(
        n_blades: i64,
        nu: f64,
        kappa: f64,
        c_axial: f64,
        c_torsional: f64,
        psi: f64,
        omega: f64,
    ) -> PyResult<Self> {
        let p = DimensionlessParams {
            n_blades: blades(n_blades)?,
            nu,
            kappa,
            c_axial,
            c_torsional,
            psi,
            omega,
        };
        p.validate().map_err(py_err)?;
        Ok(Point::from_params(&p))
    }

    /// Delay Δτ = 2π/(NΩ) (eq. 22).
    #[getter]
    fn delay(&self) -> f64 {
        self.params().delay()
    }

    /// The seven values as a dict (the CLI's JSON names).
    #[pyo3(name = "to_dict")]
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.params())
    }

    /// A copy with some values replaced (validated).
    #[pyo3(signature = (*, n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None))]
    fn replace(
        &self,
        n_blades: Option<i64>,
        nu: Option<f64>,
        kappa: Option<f64>,
        c_axial: Option<f64>,
        c_torsional: Option<f64>,
        psi: Option<f64>,
        omega: Option<f64>,
    ) -> PyResult<Self> {
        let kw = Keywords {
            n_blades,
            nu,
            kappa,
            c_axial,
            c_torsional,
            psi,
            omega,
        };
        let p = kw.apply(self.params())?;
        p.validate().map_err(py_err)?;
        Ok(Point::from_params(&p))
    }

    fn __repr__(&self) -> String {
        format!(
            "Point(n_blades={}, nu={}, kappa={}, c_axial={}, c_torsional={}, psi={}, omega={})",
            self.n_blades,
            self.nu,
            self.kappa,
            self.c_axial,
            self.c_torsional,
            self.psi,
            self.omega
        )
    }
}

/// The point keywords every function accepts (override `point=`).
#[derive(Default, Clone, Copy)]
struct Keywords {
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
}

impl Keywords {
    /// `p` with the given keywords replaced (not validated, except the blade count).
    fn apply(&self, mut p: DimensionlessParams) -> PyResult<DimensionlessParams> {
        if let Some(n) = self.n_blades {
            p.n_blades = blades(n)?;
        }
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut p.nu, self.nu);
        set(&mut p.kappa, self.kappa);
        set(&mut p.c_axial, self.c_axial);
        set(&mut p.c_torsional, self.c_torsional);
        set(&mut p.psi, self.psi);
        set(&mut p.omega, self.omega);
        Ok(p)
    }
}

/// The CLI's default point (N = 4, ν = 0.1, κ = 0.5, c_A = c_T = 0.05, Ψ = 2, Ω = 1).
fn cli_default() -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 0.5,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 2.0,
        omega: 1.0,
    }
}

/// Where a point came from: the friction shares of a rig matter to `simulate`.
struct Resolved {
    params: DimensionlessParams,
    /// (W_f/W_c0, T_f/T_c0) of a rig's steady state.
    friction: Option<(f64, f64)>,
}

/// `point=` (a `Point`, a `Rig` at its operating point, a dict of keywords, or `None` for the
/// CLI defaults) with the keywords on top; not validated.
fn resolve(point: Option<&Bound<'_, PyAny>>, kw: &Keywords) -> PyResult<Resolved> {
    let (base, friction) = match point {
        None => (cli_default(), None),
        Some(obj) if obj.is_none() => (cli_default(), None),
        Some(obj) => {
            if let Ok(p) = obj.cast::<Point>() {
                (p.get().params(), None)
            } else if let Ok(r) = obj.cast::<Rig>() {
                let r = r.get();
                if r.distributed().is_some() {
                    return Err(value_error(DISTRIBUTED_POINT.into()));
                }
                let (p, f) = r.operating_params()?;
                (p, Some(f))
            } else if let Ok(d) = obj.cast::<PyDict>() {
                (point_from_dict(d)?, None)
            } else {
                return Err(PyTypeError::new_err(format!(
                    "point must be a drillstab.Point, a drillstab.Rig or a dict, got {}",
                    obj.get_type().name()?
                )));
            }
        }
    };
    Ok(Resolved {
        params: kw.apply(base)?,
        friction,
    })
}

/// Why a rig with `model = "distributed"` is not a point of the lumped functions.
const DISTRIBUTED_POINT: &str = "point: the rig's model is distributed (a wave string): use its methods rig.roots(), rig.critical(), rig.map(), rig.simulate(), or rig.with_model(\"lumped\") for the lumped model of the same rig";

/// A point from a dict of the `Point` keywords (missing ones: the CLI defaults).
fn point_from_dict(d: &Bound<'_, PyDict>) -> PyResult<DimensionlessParams> {
    let mut kw = Keywords::default();
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        let f = || -> PyResult<f64> { v.extract::<f64>() };
        match k.as_str() {
            "n_blades" => kw.n_blades = Some(v.extract::<i64>()?),
            "nu" => kw.nu = Some(f()?),
            "kappa" => kw.kappa = Some(f()?),
            "c_axial" => kw.c_axial = Some(f()?),
            "c_torsional" => kw.c_torsional = Some(f()?),
            "psi" => kw.psi = Some(f()?),
            "omega" => kw.omega = Some(f()?),
            other => {
                return Err(PyTypeError::new_err(format!(
                    "unknown point key {other:?} (expected n_blades, nu, kappa, c_axial, c_torsional, psi, omega)"
                )));
            }
        }
    }
    kw.apply(cli_default())
}

fn validated(p: DimensionlessParams) -> PyResult<DimensionlessParams> {
    p.validate().map_err(py_err)?;
    Ok(p)
}

/// A parameter name as the CLI spells it, or the `Point` keyword.
fn parameter(name: &str, what: &str) -> PyResult<Parameter> {
    let cli = match name {
        "c_axial" => "ca",
        "c_torsional" => "ct",
        other => other,
    };
    Parameter::from_name(cli).ok_or_else(|| {
        value_error(format!(
            "{what} must be one of omega, psi, kappa, nu, ca, ct, got {name}"
        ))
    })
}

/// Set `vary` to `value` as the CLI's `set_flag` does (for ΨΩ: Ψ = value/Ω).
fn set_parameter(p: &mut DimensionlessParams, vary: Parameter, value: f64) {
    match vary {
        Parameter::PsiOmega => p.psi = value / p.omega,
        other => *p = other.with(p, value),
    }
}

// ---------------------------------------------------------------------------------------------
// roots

/// The rightmost characteristic roots of D(λ) = ν²·det(λI − A − e^{−λΔτ}B) (ERRATA §1) and the
/// verdict.
#[pyclass(frozen, module = "drillstab")]
pub struct Roots {
    spectrum: Spectrum,
    params: DimensionlessParams,
    shown: usize,
}

#[derive(Serialize)]
struct RootsJson<'a> {
    verdict: &'static str,
    spectral_abscissa: Option<f64>,
    unstable_count: Option<usize>,
    spectral_unstable_count: Option<usize>,
    drift_root_removed: bool,
    roots: &'a [drillstab::spectrum::Root],
    floor: f64,
    complete: bool,
    count_right_of_floor: Option<usize>,
    collocation_nodes: usize,
    windows: usize,
    notes: &'a [String],
    parameters: DimensionlessParams,
}

impl Roots {
    fn shown(&self) -> &[drillstab::spectrum::Root] {
        &self.spectrum.roots[..self.shown]
    }
}

#[pymethods]
impl Roots {
    /// λ (complex128), by decreasing real part (conjugates both listed).
    #[getter]
    fn roots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.lambda()))
    }
    /// Relative residual |D(λ)|/scale of each root after Newton.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.residual))
    }
    /// Share of each root's motion in the axial factor (NaN when not defined).
    #[getter]
    fn axial_fractions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(
            py,
            self.shown()
                .iter()
                .map(|r| r.axial_fraction.unwrap_or(f64::NAN)),
        )
    }
    /// Mode label of each root: "axial", "torsional" or "coupled".
    #[getter]
    fn modes(&self) -> Vec<&'static str> {
        self.shown().iter().map(|r| r.mode.as_str()).collect()
    }
    /// "stable", "unstable" or "marginal".
    #[getter]
    fn verdict(&self) -> &'static str {
        self.spectrum.verdict.as_str()
    }
    /// Roots with Re λ > 0 by the argument principle (None if the count failed).
    #[getter]
    fn unstable_count(&self) -> Option<usize> {
        self.spectrum.unstable_count
    }
    /// max Re λ (drift root excluded); NaN if no root was found.
    #[getter]
    fn spectral_abscissa(&self) -> f64 {
        self.spectrum.spectral_abscissa
    }
    /// Every root right of this floor is listed (when `complete`).
    #[getter]
    fn floor(&self) -> f64 {
        self.spectrum.floor
    }
    /// Whether the list matches the argument-principle count right of the floor.
    #[getter]
    fn complete(&self) -> bool {
        self.spectrum.complete
    }
    /// Whether the drift root λ = 0 (κ = 0) was set aside.
    #[getter]
    fn drift_root_removed(&self) -> bool {
        self.spectrum.drift_root_removed
    }
    /// Why the verdict is marginal or the list incomplete.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.spectrum.notes.clone()
    }
    /// The point.
    #[getter]
    fn point(&self) -> Point {
        Point::from_params(&self.params)
    }
    /// The CLI's `drillstab roots --json` object.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.spectrum;
        to_py(
            py,
            &RootsJson {
                verdict: s.verdict.as_str(),
                spectral_abscissa: s
                    .spectral_abscissa
                    .is_finite()
                    .then_some(s.spectral_abscissa),
                unstable_count: s.unstable_count,
                spectral_unstable_count: s.spectral_unstable_count,
                drift_root_removed: s.drift_root_removed,
                roots: self.shown(),
                floor: s.floor,
                complete: s.complete,
                count_right_of_floor: s.count_right_of_floor,
                collocation_nodes: s.collocation_nodes,
                windows: s.windows,
                notes: &s.notes,
                parameters: self.params,
            },
        )
    }
    fn __len__(&self) -> usize {
        self.shown
    }
    fn __repr__(&self) -> String {
        format!(
            "Roots(verdict={:?}, unstable_count={}, spectral_abscissa={:e}, {} roots)",
            self.verdict(),
            self.spectrum
                .unstable_count
                .map_or("None".to_string(), |c| c.to_string()),
            self.spectrum.spectral_abscissa,
            self.shown
        )
    }
}

/// The CLI's checks of `--count` and `--floor`.
fn spectrum_config(count: Option<i64>, floor: Option<f64>) -> PyResult<SpectrumConfig> {
    if let Some(k) = count
        && k <= 0
    {
        return Err(value_error(format!("count must be >= 1, got {k}")));
    }
    if let Some(f) = floor
        && !f.is_finite()
    {
        return Err(value_error(format!("floor must be finite, got {f}")));
    }
    Ok(SpectrumConfig {
        min_real_part: floor,
        ..SpectrumConfig::default()
    })
}

fn roots_of(
    p: &DimensionlessParams,
    cfg: &SpectrumConfig,
    count: Option<i64>,
) -> drillstab::Result<Roots> {
    let spectrum = drill_string_spectrum(p, cfg)?;
    let shown = count
        .map_or(usize::MAX, |k| usize::try_from(k).unwrap_or(usize::MAX))
        .min(spectrum.roots.len());
    Ok(Roots {
        spectrum,
        params: *p,
        shown,
    })
}

/// Rightmost characteristic roots and the verdict (`drillstab roots`).
#[pyfunction]
#[pyo3(signature = (point=None, *, n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None, count=None, floor=None))]
fn roots(
    py: Python<'_>,
    point: Option<&Bound<'_, PyAny>>,
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
    count: Option<i64>,
    floor: Option<f64>,
) -> PyResult<Roots> {
    let kw = Keywords {
        n_blades,
        nu,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    };
    let cfg = spectrum_config(count, floor)?;
    let p = validated(resolve(point, &kw)?.params)?;
    py.detach(|| roots_of(&p, &cfg, count)).map_err(py_err)
}

/// Seconds per call of the Rust spectrum alone (no Python in the loop), for `bench.py`.
#[pyfunction]
#[pyo3(signature = (point, repeat))]
fn _bench_roots(py: Python<'_>, point: &Bound<'_, PyAny>, repeat: usize) -> PyResult<f64> {
    let p = validated(resolve(Some(point), &Keywords::default())?.params)?;
    let cfg = SpectrumConfig::default();
    py.detach(|| {
        let start = std::time::Instant::now();
        for _ in 0..repeat.max(1) {
            std::hint::black_box(drill_string_spectrum(std::hint::black_box(&p), &cfg)?);
        }
        Ok(start.elapsed().as_secs_f64() / repeat.max(1) as f64)
    })
    .map_err(py_err)
}

// ---------------------------------------------------------------------------------------------
// critical

#[derive(Serialize)]
struct TransitionJson {
    value: f64,
    direction: &'static str,
    frequency: f64,
    mode: &'static str,
    lobe: u32,
    axial_fraction: Option<f64>,
    residual: f64,
    l1: Option<f64>,
    criticality: Option<&'static str>,
}

/// Every crossing of the imaginary axis along a line of one parameter (`drillstab critical`).
#[pyfunction]
#[pyo3(signature = (point=None, *, vary="psi", start=0.0, stop=30.0, mode="all", n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None))]
fn critical<'py>(
    py: Python<'py>,
    point: Option<&Bound<'py, PyAny>>,
    vary: &str,
    start: f64,
    stop: f64,
    mode: &str,
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = Keywords {
        n_blades,
        nu,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    };
    let vary = parameter(vary, "vary")?;
    for (name, v) in [("start", start), ("stop", stop)] {
        if !v.is_finite() {
            return Err(value_error(format!("{name} must be finite, got {v}")));
        }
    }
    let mode = match mode {
        "all" => ModeFilter::All,
        "axial" => ModeFilter::Axial,
        "torsional" => ModeFilter::Torsional,
        other => {
            return Err(value_error(format!(
                "mode must be one of all, axial, torsional, got {other}"
            )));
        }
    };
    let mut base = resolve(point, &kw)?.params;
    // the varied parameter's own value is ignored: validate the rest at the start value
    set_parameter(&mut base, vary, start);
    let base = vary.with(&validated(base)?, start);
    let budget = Budget::new();
    let config = CrossingConfig {
        mode,
        budget: budget.clone(),
        ..CrossingConfig::default()
    };
    let r = interruptible(py, &budget, || {
        crossings_along(&base, vary, start, stop, &config)
    })?
    .map_err(py_err)?;
    let list: Vec<TransitionJson> = r
        .transitions
        .iter()
        .map(|t| TransitionJson {
            value: t.value,
            direction: match t.direction {
                Direction::Destabilizing => "destabilizing",
                Direction::Stabilizing => "stabilizing",
            },
            frequency: t.frequency,
            mode: t.mode.as_str(),
            lobe: t.lobe,
            axial_fraction: t.axial_fraction,
            residual: t.residual,
            l1: t.l1,
            criticality: t.criticality.map(|c| c.as_str()),
        })
        .collect();
    to_py(py, &list)
}

// ---------------------------------------------------------------------------------------------
// charts

/// Most cells of one chart (a bound against exhausting memory; 10⁷ cells take hours anyway).
const MAX_CELLS: usize = 10_000_000;

/// An axis `(name, lo, hi)` or `(name, lo, hi, cells)`.
fn axis(obj: &Bound<'_, PyAny>, default_cells: usize, what: &str) -> PyResult<Axis> {
    let t = obj.cast::<PyTuple>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a tuple (name, lo, hi) or (name, lo, hi, cells)"
        ))
    })?;
    if !(3..=4).contains(&t.len()) {
        return Err(value_error(format!(
            "{what} must be (name, lo, hi) or (name, lo, hi, cells), got {} items",
            t.len()
        )));
    }
    let name: String = t.get_item(0)?.extract()?;
    let parameter = parameter(&name, "axis parameter")?;
    let lo: f64 = t.get_item(1)?.extract()?;
    let hi: f64 = t.get_item(2)?.extract()?;
    let cells = if t.len() == 4 {
        let c: i64 = t.get_item(3)?.extract()?;
        usize::try_from(c)
            .map_err(|_| value_error(format!("{} cells must be >= 2, got {c}", parameter.name())))?
    } else {
        default_cells
    };
    let a = Axis {
        parameter,
        lo,
        hi,
        cells,
    };
    a.validate().map_err(py_err)?;
    Ok(a)
}

fn check_cells(nx: usize, ny: usize) -> PyResult<()> {
    if nx.saturating_mul(ny) > MAX_CELLS {
        return Err(value_error(format!(
            "cells must be at most {MAX_CELLS} in all, got {nx} x {ny}"
        )));
    }
    Ok(())
}

/// A stability chart: cells (row j = y index, column i = x index) and boundary curves.
#[pyclass(frozen, module = "drillstab")]
pub struct Chart {
    chart: StabilityChart,
}

fn opt_count(v: Option<usize>) -> i64 {
    v.map_or(-1, |c| c as i64)
}

impl Chart {
    fn grid<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(usize) -> i64,
    ) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let c = &self.chart;
        let flat: Vec<i64> = (0..c.states.len()).map(f).collect();
        PyArray1::from_vec(py, flat).reshape([c.y.cells, c.x.cells])
    }
}

#[pymethods]
impl Chart {
    /// Cell centres along x.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a = self.chart.x;
        PyArray1::from_iter(py, (0..a.cells).map(|i| a.centre(i)))
    }
    /// Cell centres along y.
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a = self.chart.y;
        PyArray1::from_iter(py, (0..a.cells).map(|i| a.centre(i)))
    }
    /// Names of the axes' parameters (x, y).
    #[getter]
    fn axes(&self) -> (&'static str, &'static str) {
        (self.chart.x.parameter.name(), self.chart.y.parameter.name())
    }
    /// Unstable roots per cell, shape (len(y), len(x)); −1 where undetermined.
    #[getter]
    fn unstable_count<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let c = &self.chart;
        self.grid(py, |k| match c.states[k] {
            CellState::Undetermined => -1,
            _ => opt_count(c.counts[k]),
        })
    }
    /// The cell's own count as stored (the CLI CSV's `unstable_count`; −1 where empty).
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let c = &self.chart;
        self.grid(py, |k| opt_count(c.counts[k]))
    }
    /// The count implied by the column crossings (the CSV's `implied_count`; −1 where empty).
    #[getter]
    fn implied_count<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let c = &self.chart;
        self.grid(py, |k| opt_count(c.implied[k]))
    }
    /// Spectral abscissa per cell (only with `abscissa=True`; NaN where it failed).
    #[getter]
    fn abscissa<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let c = &self.chart;
        c.abscissa
            .as_ref()
            .map(|a| {
                let flat: Vec<f64> = a.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
                PyArray1::from_vec(py, flat).reshape([c.y.cells, c.x.cells])
            })
            .transpose()
    }
    /// "stable", "unstable" or "undetermined" per cell, shape (len(y), len(x)).
    #[getter]
    fn verdict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = &self.chart;
        let rows = (0..c.y.cells)
            .map(|j| {
                let row: Vec<&str> = (0..c.x.cells)
                    .map(|i| match c.states[j * c.x.cells + i] {
                        CellState::Stable => "stable",
                        CellState::Unstable => "unstable",
                        CellState::Undetermined => "undetermined",
                    })
                    .collect();
                PyList::new(py, row)
            })
            .collect::<PyResult<Vec<_>>>()?;
        py.import("numpy")?
            .call_method1("array", (PyList::new(py, rows)?,))
    }
    /// Cells where the grid count and the curves disagree after the retry.
    #[getter]
    fn undetermined(&self) -> usize {
        self.chart.disagreements
    }
    /// Boundary curves: dicts with `mode` (str) and arrays `x`, `y`, `frequency`, `lobe`,
    /// `axial_fraction` (NaN where undefined).
    #[getter]
    fn curves<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        curves_list(py, &self.chart)
    }
    /// The fixed parameters.
    #[getter]
    fn base(&self) -> Point {
        Point::from_params(&self.chart.base)
    }
    /// The whole chart as the library serialises it (the CLI's `--json` `chart` object).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.chart)
    }
    fn __repr__(&self) -> String {
        let c = &self.chart;
        format!(
            "Chart({} x {} cells of {} x {}, {} undetermined, {} curves)",
            c.x.cells,
            c.y.cells,
            c.x.parameter.name(),
            c.y.parameter.name(),
            c.disagreements,
            c.curves.len()
        )
    }
}

fn curves_list<'py>(py: Python<'py>, c: &StabilityChart) -> PyResult<Bound<'py, PyList>> {
    let items = c
        .curves
        .iter()
        .map(|curve| {
            let d = PyDict::new(py);
            d.set_item("mode", curve.mode.as_str())?;
            let pts = &curve.points;
            d.set_item("x", PyArray1::from_iter(py, pts.iter().map(|p| p.x)))?;
            d.set_item("y", PyArray1::from_iter(py, pts.iter().map(|p| p.y)))?;
            d.set_item(
                "frequency",
                PyArray1::from_iter(py, pts.iter().map(|p| p.frequency)),
            )?;
            d.set_item(
                "lobe",
                PyArray1::from_iter(py, pts.iter().map(|p| i64::from(p.lobe))),
            )?;
            d.set_item(
                "axial_fraction",
                PyArray1::from_iter(py, pts.iter().map(|p| p.axial_fraction.unwrap_or(f64::NAN))),
            )?;
            d.set_item(
                "l1",
                PyArray1::from_iter(py, pts.iter().map(|p| p.l1.unwrap_or(f64::NAN))),
            )?;
            d.set_item(
                "criticality",
                pts.iter()
                    .map(|p| p.criticality.map_or("", |c| c.as_str()))
                    .collect::<Vec<_>>(),
            )?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// Resolve and check a chart's inputs as `drillstab chart` does.
fn chart_inputs(
    point: Option<&Bound<'_, PyAny>>,
    kw: &Keywords,
    x: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
) -> PyResult<(DimensionlessParams, Axis, Axis)> {
    let x = axis(x, 160, "x")?;
    let y = axis(y, 120, "y")?;
    check_cells(x.cells, y.cells)?;
    let mut base = resolve(point, kw)?.params;
    // the axes' own values are replaced by the axis ranges: validate the rest at a corner
    for a in [x, y] {
        set_parameter(&mut base, a.parameter, a.lo);
    }
    Ok((validated(base)?, x, y))
}

/// A stability chart in the plane of two parameters (`drillstab chart`).
#[pyfunction]
#[pyo3(
    signature = (point=None, *, x=None, y=None, abscissa=false, n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None),
    text_signature = "(point=None, *, x=('omega', 0.1, 20.0, 200), y=('psi', 0.0, 15.0, 150), abscissa=False, n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None)"
)]
fn chart(
    py: Python<'_>,
    point: Option<&Bound<'_, PyAny>>,
    x: Option<&Bound<'_, PyAny>>,
    y: Option<&Bound<'_, PyAny>>,
    abscissa: bool,
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
) -> PyResult<Chart> {
    let kw = Keywords {
        n_blades,
        nu,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    };
    let dx = ("omega", 0.1, 20.0, 200).into_bound_py_any(py)?;
    let dy = ("psi", 0.0, 15.0, 150).into_bound_py_any(py)?;
    let (base, x, y) = chart_inputs(point, &kw, x.unwrap_or(&dx), y.unwrap_or(&dy))?;
    let budget = Budget::new();
    let config = ChartConfig {
        abscissa,
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let chart =
        interruptible(py, &budget, || compute_chart(&base, x, y, &config))?.map_err(py_err)?;
    Ok(Chart { chart })
}

/// The nonlinear envelope of a plane (`drillstab chart --nonlinear`): two simulations per cell
/// until settled, classified. Returns a dict: `class` (list of rows of class names), `ssi`,
/// `stick_fraction`, `off_bottom_fraction`, `period`, `torque_peak_to_peak` (float arrays
/// (ny, nx), NaN where absent), `settled` and `linear` (lists of rows: bool, and "stable",
/// "unstable" or "undetermined"), `counts` (class → cells), `x`, `y` (axis dicts) and
/// `chart` (the linear `Chart`).
#[pyfunction]
#[pyo3(
    signature = (point=None, *, x=None, y=None, duration=400.0, axial_boundary="feed", n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None),
    text_signature = "(point=None, *, x=('omega', 0.5, 3.0, 16), y=('psi', 0.02, 0.4, 12), duration=400.0, axial_boundary='feed', n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None)"
)]
fn envelope<'py>(
    py: Python<'py>,
    point: Option<&Bound<'py, PyAny>>,
    x: Option<&Bound<'py, PyAny>>,
    y: Option<&Bound<'py, PyAny>>,
    duration: f64,
    axial_boundary: &str,
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    use drillstab::envelope::{EnvelopeConfig, compute_envelope};
    let kw = Keywords {
        n_blades,
        nu,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    };
    if !(duration.is_finite() && duration > 0.0) {
        return Err(value_error(format!(
            "duration must be finite and > 0, got {duration}"
        )));
    }
    let dx = ("omega", 0.5, 3.0, 16).into_bound_py_any(py)?;
    let dy = ("psi", 0.02, 0.4, 12).into_bound_py_any(py)?;
    let (base, x, y) = chart_inputs(point, &kw, x.unwrap_or(&dx), y.unwrap_or(&dy))?;
    let budget = Budget::new();
    let cfg = EnvelopeConfig {
        duration,
        axial_boundary: AxialBoundary::from_name(axial_boundary).map_err(py_err)?,
        budget: budget.clone(),
        ..EnvelopeConfig::default()
    };
    let chart_config = ChartConfig {
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let e = interruptible(py, &budget, || {
        compute_envelope(&base, x, y, &chart_config, &cfg)
    })?
    .map_err(py_err)?;
    let (nx, ny) = (x.cells, y.cells);
    let rows = |f: &dyn Fn(&drillstab::envelope::CellOutcome) -> Value| -> Value {
        Value::Array(
            (0..ny)
                .map(|j| Value::Array((0..nx).map(|i| f(&e.cells[j * nx + i])).collect()))
                .collect(),
        )
    };
    let floats = |f: &dyn Fn(&drillstab::envelope::CellOutcome) -> Option<f64>| {
        let flat: Vec<f64> = e.cells.iter().map(|c| f(c).unwrap_or(f64::NAN)).collect();
        PyArray1::from_vec(py, flat).reshape([ny, nx])
    };
    let out = PyDict::new(py);
    out.set_item("class", to_py(py, &rows(&|c| Value::from(c.class.name())))?)?;
    out.set_item("ssi", floats(&|c| c.ssi)?)?;
    out.set_item("stick_fraction", floats(&|c| Some(c.stick_fraction))?)?;
    out.set_item(
        "off_bottom_fraction",
        floats(&|c| Some(c.off_bottom_fraction))?,
    )?;
    out.set_item("period", floats(&|c| c.period)?)?;
    out.set_item("torque_peak_to_peak", floats(&|c| c.torque_peak_to_peak)?)?;
    out.set_item("settled", to_py(py, &rows(&|c| Value::from(c.settled)))?)?;
    out.set_item(
        "linear",
        to_py(
            py,
            &rows(&|c| {
                Value::from(match c.linearly_stable {
                    Some(true) => "stable",
                    Some(false) => "unstable",
                    None => "undetermined",
                })
            }),
        )?,
    )?;
    let counts = PyDict::new(py);
    for (class, n) in &e.counts {
        counts.set_item(class.name(), *n)?;
    }
    out.set_item("counts", counts)?;
    out.set_item("x", to_py(py, &json(&x))?)?;
    out.set_item("y", to_py(py, &json(&y))?)?;
    out.set_item("chart", Chart { chart: e.linear })?;
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// batches

/// Points from a list (of `Point`, dict or `Rig`) or a structured numpy array whose fields are
/// `Point` keywords (missing fields: the CLI defaults). Validated; the error names the index.
fn points_of(points: &Bound<'_, PyAny>) -> PyResult<Vec<DimensionlessParams>> {
    let names = points
        .getattr("dtype")
        .and_then(|d| d.getattr("names"))
        .ok()
        .filter(|n| !n.is_none());
    let raw: Vec<DimensionlessParams> = if let Some(names) = names {
        let names: Vec<String> = names.extract()?;
        let np = points.py().import("numpy")?;
        let n: usize = points.len()?;
        let mut out = vec![cli_default(); n];
        for name in &names {
            let col = np.call_method1("ascontiguousarray", (points.get_item(name)?, "float64"))?;
            let col = col.cast_into::<PyArray1<f64>>()?;
            let col = col.readonly();
            let col = col
                .as_slice()
                .map_err(|e| value_error(format!("points[{name:?}]: {e}")))?;
            for (p, &v) in out.iter_mut().zip(col) {
                match name.as_str() {
                    "n_blades" => {
                        if v.fract() != 0.0 || !v.is_finite() {
                            return Err(value_error(format!(
                                "blades must be an integer >= 1, got {v}"
                            )));
                        }
                        p.n_blades = blades(v as i64)?;
                    }
                    "nu" => p.nu = v,
                    "kappa" => p.kappa = v,
                    "c_axial" => p.c_axial = v,
                    "c_torsional" => p.c_torsional = v,
                    "psi" => p.psi = v,
                    "omega" => p.omega = v,
                    other => {
                        return Err(PyTypeError::new_err(format!(
                            "unknown point field {other:?} (expected n_blades, nu, kappa, c_axial, c_torsional, psi, omega)"
                        )));
                    }
                }
            }
        }
        out
    } else {
        points
            .try_iter()?
            .map(|item| Ok(resolve(Some(&item?), &Keywords::default())?.params))
            .collect::<PyResult<Vec<_>>>()?
    };
    raw.into_iter()
        .enumerate()
        .map(|(i, p)| {
            p.validate()
                .map_err(|e| value_error(format!("points[{i}]: {e}")))?;
            Ok(p)
        })
        .collect()
}

/// On a numerical failure: raise, or put None in its place.
fn on_error(errors: &str) -> PyResult<bool> {
    match errors {
        "raise" => Ok(true),
        "none" => Ok(false),
        other => Err(value_error(format!(
            "errors must be one of raise, none, got {other}"
        ))),
    }
}

fn batch<T, U: Send>(
    py: Python<'_>,
    results: Vec<drillstab::Result<U>>,
    raise: bool,
    wrap: impl Fn(U) -> T,
) -> PyResult<Vec<Option<T>>> {
    let _ = py;
    results
        .into_iter()
        .enumerate()
        .map(|(i, r)| match r {
            Ok(v) => Ok(Some(wrap(v))),
            Err(e) if raise => {
                let e = py_err(e);
                Err(match e.is_instance_of::<PyValueError>(py) {
                    true => value_error(format!("points[{i}]: {}", e.value(py))),
                    false => NumericalError::new_err(format!("points[{i}]: {}", e.value(py))),
                })
            }
            Err(_) => Ok(None),
        })
        .collect()
}

/// `roots` at many points, in parallel (rayon; `RAYON_NUM_THREADS` sets the threads).
#[pyfunction]
#[pyo3(signature = (points, *, count=None, floor=None, errors="raise"))]
fn roots_many(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    count: Option<i64>,
    floor: Option<f64>,
    errors: &str,
) -> PyResult<Vec<Option<Roots>>> {
    let raise = on_error(errors)?;
    let budget = Budget::new();
    let cfg = SpectrumConfig {
        budget: budget.clone(),
        ..spectrum_config(count, floor)?
    };
    let pts = points_of(points)?;
    let results = interruptible(py, &budget, || {
        pts.par_iter()
            .map(|p| roots_of(p, &cfg, count))
            .collect::<Vec<_>>()
    })?;
    batch(py, results, raise, |r| r)
}

/// `chart` at many base points, in parallel (rayon; each chart is parallel inside too).
#[pyfunction]
#[pyo3(
    signature = (points, *, x=None, y=None, abscissa=false, errors="raise"),
    text_signature = "(points, *, x=('omega', 0.1, 20.0, 200), y=('psi', 0.0, 15.0, 150), abscissa=False, errors='raise')"
)]
fn chart_many(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    x: Option<&Bound<'_, PyAny>>,
    y: Option<&Bound<'_, PyAny>>,
    abscissa: bool,
    errors: &str,
) -> PyResult<Vec<Option<Chart>>> {
    let raise = on_error(errors)?;
    let dx = ("omega", 0.1, 20.0, 200).into_bound_py_any(py)?;
    let dy = ("psi", 0.0, 15.0, 150).into_bound_py_any(py)?;
    let (x, y) = (x.unwrap_or(&dx), y.unwrap_or(&dy));
    let x = axis(x, 160, "x")?;
    let y = axis(y, 120, "y")?;
    check_cells(x.cells, y.cells)?;
    let bases = points_of(points)?
        .into_iter()
        .map(|mut p| {
            for a in [x, y] {
                set_parameter(&mut p, a.parameter, a.lo);
            }
            p
        })
        .collect::<Vec<_>>();
    let budget = Budget::new();
    let config = ChartConfig {
        abscissa,
        budget: budget.clone(),
        ..ChartConfig::default()
    };
    let results = interruptible(py, &budget, || {
        bases
            .par_iter()
            .map(|p| compute_chart(p, x, y, &config))
            .collect::<Vec<_>>()
    })?;
    batch(py, results, raise, |chart| Chart { chart })
}

// ---------------------------------------------------------------------------------------------
// simulate

/// A nonlinear run in time (state-dependent delay, stick-slip, bit bounce): the CLI's CSV
/// columns as arrays, the measures and the stop reason.
#[pyclass(frozen, module = "drillstab")]
pub struct Simulation {
    /// Sample columns by name (serde names of `drillstab::simulate::Sample`).
    columns: Vec<(String, Column)>,
    measures: Value,
    stop: Value,
    events: Value,
    steps: usize,
    rejected: usize,
    /// The energy balance's relative residual, the tolerance run at and the reruns for the
    /// energy target.
    energy: (f64, f64, usize),
    params: DimensionlessParams,
}

enum Column {
    Numbers(Vec<f64>),
    Labels(Vec<String>),
}

/// The keys of a serialised struct in declaration order (serde_json's `Value` sorts them).
struct OrderedKeys(Vec<String>);

impl<'de> serde::Deserialize<'de> for OrderedKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Keys;
        impl<'de> serde::de::Visitor<'de> for Keys {
            type Value = OrderedKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<OrderedKeys, A::Error> {
                let mut keys = Vec::new();
                while let Some((k, _)) = m.next_entry::<String, serde::de::IgnoredAny>()? {
                    keys.push(k);
                }
                Ok(OrderedKeys(keys))
            }
        }
        d.deserialize_map(Keys)
    }
}

/// Split samples into columns named and ordered as the struct's serde fields (numbers →
/// float, null → NaN, strings → labels): new fields of `Sample` appear without changes here.
fn columns<T: Serialize>(samples: &[T]) -> Vec<(String, Column)> {
    let Some(first) = samples.first() else {
        return Vec::new();
    };
    let keys = serde_json::to_string(first)
        .ok()
        .and_then(|s| serde_json::from_str::<OrderedKeys>(&s).ok())
        .map_or_else(Vec::new, |k| k.0);
    let values: Vec<Value> = samples.iter().map(json).collect();
    keys.into_iter()
        .map(|key| {
            let col = if values[0][&key].is_string() {
                Column::Labels(
                    values
                        .iter()
                        .map(|s| s[&key].as_str().unwrap_or("").to_string())
                        .collect(),
                )
            } else {
                Column::Numbers(
                    values
                        .iter()
                        .map(|s| s[&key].as_f64().unwrap_or(f64::NAN))
                        .collect(),
                )
            };
            (key, col)
        })
        .collect()
}

fn column_to_py<'py>(py: Python<'py>, c: &Column) -> PyResult<Bound<'py, PyAny>> {
    match c {
        Column::Numbers(v) => Ok(PyArray1::from_slice(py, v).into_any()),
        Column::Labels(v) => py
            .import("numpy")?
            .call_method1("array", (PyList::new(py, v)?,)),
    }
}

/// A run's column `name` as a numpy array; a missing one is a `KeyError` (`run.column(name)`),
/// or, for an attribute lookup (`run.bit_speed`), the `AttributeError` of class `class`.
fn named_column<'py>(
    py: Python<'py>,
    columns: &[(String, Column)],
    name: &str,
    attribute_of: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    match (columns.iter().find(|(k, _)| k == name), attribute_of) {
        (Some((_, c)), _) => column_to_py(py, c),
        (None, None) => Err(pyo3::exceptions::PyKeyError::new_err(name.to_string())),
        (None, Some(class)) => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "'{class}' object has no attribute '{name}'"
        ))),
    }
}

/// The serde variant name of a serialised enum (`"finished"`, or the key of `{"stalled": …}`).
fn variant_name(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Object(o) => o.keys().next().cloned().unwrap_or_default(),
        other => other.to_string(),
    }
}

#[pymethods]
impl Simulation {
    /// Dimensionless time τ = ω_T t of each sample.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, "t")
    }
    /// Column names (the CLI CSV's header).
    #[getter]
    fn column_names(&self) -> Vec<String> {
        self.columns.iter().map(|(k, _)| k.clone()).collect()
    }
    /// One column by name (also available as an attribute: `run.bit_speed`).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        named_column(py, &self.columns, name, None)
    }
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        named_column(py, &self.columns, name, Some("Simulation"))
    }
    /// Growth rate, frequency, SSI, stick and off-bottom fractions, … (the CLI's JSON names).
    #[getter]
    fn measures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.measures)
    }
    /// Why the run ended: the serde name of the stop reason (e.g. "finished", "stalled").
    #[getter]
    fn stop(&self) -> String {
        variant_name(&self.stop)
    }
    /// The stop reason as the CLI's JSON `stop` value (with its time, depth, …).
    #[getter]
    fn stop_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.stop)
    }
    /// Events (stick, lift-off, …) as dicts.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.events)
    }
    /// Accepted and rejected integrator steps.
    #[getter]
    fn steps(&self) -> (usize, usize) {
        (self.steps, self.rejected)
    }
    /// The lab-frame energy balance's relative residual (the CLI's `energy_residual`).
    #[getter]
    fn energy_residual(&self) -> f64 {
        self.energy.0
    }
    /// The relative tolerance the run was integrated at (1e-8, or tighter where the energy
    /// target 1e-6 made it run again; the CLI's `rtol`).
    #[getter]
    fn rtol(&self) -> f64 {
        self.energy.1
    }
    /// How often the run was run again at a tighter tolerance for the energy target (the
    /// CLI's `reruns`).
    #[getter]
    fn reruns(&self) -> usize {
        self.energy.2
    }
    /// The point.
    #[getter]
    fn point(&self) -> Point {
        Point::from_params(&self.params)
    }
    fn __dir__(&self) -> Vec<String> {
        let mut v: Vec<String> = [
            "t",
            "column_names",
            "column",
            "measures",
            "stop",
            "stop_info",
            "events",
            "steps",
            "energy_residual",
            "rtol",
            "reruns",
            "point",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(self.columns.iter().map(|(k, _)| k.clone()));
        v
    }
    fn __repr__(&self) -> String {
        let n = self.columns.first().map_or(0, |(_, c)| match c {
            Column::Numbers(v) => v.len(),
            Column::Labels(v) => v.len(),
        });
        format!("Simulation({n} samples, stop={:?})", self.stop())
    }
}

/// The nonlinear model in time (`drillstab simulate`). `energy_target` (default 1e-6, `None`
/// for one run at rtol 1e-8): a run whose energy balance misses it beyond rounding is run again
/// at a tighter tolerance (the CLI's `--energy-target`).
#[pyfunction]
#[pyo3(signature = (point=None, *, duration=200.0, perturb=1e-6, energy_target=Some(drillstab::simulate::DEFAULT_ENERGY_TARGET), wf=None, tf=None, n_blades=None, nu=None, kappa=None, c_axial=None, c_torsional=None, psi=None, omega=None))]
fn simulate(
    py: Python<'_>,
    point: Option<&Bound<'_, PyAny>>,
    duration: f64,
    perturb: f64,
    energy_target: Option<f64>,
    wf: Option<f64>,
    tf: Option<f64>,
    n_blades: Option<i64>,
    nu: Option<f64>,
    kappa: Option<f64>,
    c_axial: Option<f64>,
    c_torsional: Option<f64>,
    psi: Option<f64>,
    omega: Option<f64>,
) -> PyResult<Simulation> {
    let kw = Keywords {
        n_blades,
        nu,
        kappa,
        c_axial,
        c_torsional,
        psi,
        omega,
    };
    let r = resolve(point, &kw)?;
    let p = validated(r.params)?;
    let (rig_wf, rig_tf) = r.friction.unwrap_or((0.0, 0.0));
    let budget = Budget::new();
    let cfg = SimulationConfig {
        duration,
        perturbation: perturb,
        friction_weight_ratio: wf.unwrap_or(rig_wf),
        friction_torque_ratio: tf.unwrap_or(rig_tf),
        energy_target,
        budget: budget.clone(),
        ..SimulationConfig::default()
    };
    let out = interruptible(py, &budget, move || -> drillstab::Result<_> {
        let run = run_simulation(&p, &cfg)?;
        let advance = f64::from(p.n_blades) * p.omega / (2.0 * std::f64::consts::PI);
        let m = measures(&run, p.psi, advance);
        Ok((
            columns(&run.samples),
            json(&m),
            json(&run.stop),
            json(&run.events),
            run.steps,
            run.rejected,
            (run.energy.relative_residual(), run.rtol, run.reruns),
        ))
    })?;
    let (columns, measures, stop, events, steps, rejected, energy) = out.map_err(py_err)?;
    Ok(Simulation {
        columns,
        measures,
        stop,
        events,
        steps,
        rejected,
        energy,
        params: p,
    })
}

/// Anything serialisable as a JSON value (non-finite numbers become null, as in the CLI).
fn json<T: Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

// ---------------------------------------------------------------------------------------------
// rigs and maps

/// A rig: described by geometry and materials (SI units in the key names), lumped into
/// k_T = 1/Σ L/(GJ), k_A = 1/Σ L/(EA), I, m (see `drillstab convert`); or given by its lumped
/// parameters directly (the fields of `PhysicalParams`), as `--config` of the CLI accepts.
/// A description with `model = "distributed"` is the wave string (pipe and collars as wave
/// sections, the `[distributed]` table): `roots`, `critical`, `map` and `simulate` follow the
/// model, as the CLI's `--config` does.
#[pyclass(frozen, module = "drillstab")]
pub struct Rig {
    kind: RigKind,
}

// one rig per Python object: the size of the description (with its `[top_drive]`) is irrelevant
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum RigKind {
    Description(RigDescription),
    Lumped(PhysicalParams),
}

impl Rig {
    /// The rig description when its model is the distributed (wave) string.
    fn distributed(&self) -> Option<&RigDescription> {
        match &self.kind {
            RigKind::Description(d) if d.model == StringModel::Distributed => Some(d),
            _ => None,
        }
    }
    /// The lumped branch of `roots`, `critical` and `simulate` answers a rigid top only: a
    /// controlled `[top_drive]` (which the CLI's `--config` puts in the loop) is refused,
    /// naming the key, instead of being answered as rigid.
    fn refuse_controlled_top(&self, method: &str) -> PyResult<()> {
        if let RigKind::Description(d) = &self.kind
            && let Some(td) = d.top_drive
            && td.controller != drillstab::top_drive::Tuning::Rigid
        {
            return Err(value_error(format!(
                "top_drive.controller: rig.{method}() of the lumped model takes a rigid top, got {} (Rig.map and the CLI answer the controlled top; or rig.with_model(\"distributed\"))",
                td.controller.name()
            )));
        }
        Ok(())
    }
    fn physical_params(&self) -> PyResult<PhysicalParams> {
        match &self.kind {
            RigKind::Description(d) => d.physical(None).map_err(py_err),
            RigKind::Lumped(p) => Ok(*p),
        }
    }
    /// The dimensionless point at the rig's operating point and its friction shares
    /// (W_f/W_c0, T_f/T_c0) of the steady state.
    fn operating_params(&self) -> PyResult<(DimensionlessParams, (f64, f64))> {
        let phys = self.physical_params()?;
        let ss = phys.steady_state().map_err(py_err)?;
        let p = phys.to_dimensionless().map_err(py_err)?;
        Ok((
            p,
            (
                ss.friction_weight_n / ss.cutting_weight_n,
                ss.friction_torque_n_m / ss.cutting_torque_n_m,
            ),
        ))
    }
}

/// A validation error `section.key must be …` with the file and the line of that key (the
/// CLI's message).
fn with_line(path: &str, text: &str, e: drillstab::Error) -> PyErr {
    let message = e.to_string();
    match drillstab::params::rig::key_line(text, &message) {
        Some(n) => value_error(format!("{path}, line {n}: {message}")),
        None => value_error(format!("{path}: {message}")),
    }
}

fn toml_error(path: &str, e: impl std::fmt::Display) -> PyErr {
    let message = e
        .to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    value_error(format!("{path}: {message}"))
}

/// Deserialise a dict; the error names the key (`rig: bit.blades: invalid type: …`).
fn from_value<T: serde::de::DeserializeOwned>(v: toml::Value) -> PyResult<T> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." {
            value_error(format!("rig: {inner}"))
        } else {
            value_error(format!("rig: {path}: {inner}"))
        }
    })
}

/// A range tuple (lo, hi) of floats.
fn pair(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(f64, f64)> {
    obj.extract::<(f64, f64)>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a pair (lo, hi) of numbers")))
}

#[pymethods]
impl Rig {
    /// Read a rig file (TOML: optional `model`, [pipe], [collars], [material], [bit], [rock],
    /// [damping], optional [operating], [top_drive], [distributed]), as
    /// `drillstab convert --config` does.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Rig> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| {
            let msg = format!("cannot read {shown}: {e}");
            match e.kind() {
                std::io::ErrorKind::NotFound => pyo3::exceptions::PyFileNotFoundError::new_err(msg),
                _ => pyo3::exceptions::PyOSError::new_err(msg),
            }
        })?;
        let table: toml::Table = text.parse().map_err(|e| toml_error(&shown, e))?;
        if !table.contains_key("pipe") {
            let p: PhysicalParams = toml::from_str(&text).map_err(|e| toml_error(&shown, e))?;
            p.validate().map_err(py_err)?;
            return Ok(Rig {
                kind: RigKind::Lumped(p),
            });
        }
        let desc: RigDescription = toml::from_str(&text).map_err(|e| toml_error(&shown, e))?;
        desc.validate().map_err(|e| with_line(&shown, &text, e))?;
        Ok(Rig {
            kind: RigKind::Description(desc),
        })
    }

    /// A rig from a dict with the rig file's tables and keys (or the lumped parameters).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Rig> {
        let v = py_to_toml(d.as_any(), "")?.unwrap_or(toml::Value::Table(toml::Table::new()));
        let kind = if d.contains("pipe")? {
            let desc: RigDescription = from_value(v)?;
            desc.validate().map_err(py_err)?;
            RigKind::Description(desc)
        } else {
            let p: PhysicalParams = from_value(v)?;
            p.validate().map_err(py_err)?;
            RigKind::Lumped(p)
        };
        Ok(Rig { kind })
    }

    /// The rig as a dict (the rig file's tables and keys, or the lumped parameters).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.kind {
            RigKind::Description(d) => to_py(py, d),
            RigKind::Lumped(p) => to_py(py, p),
        }
    }

    /// Lumped k_T (N·m/rad), k_A (N/m), I (kg·m²), m (kg).
    fn lumped<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let l = match &self.kind {
            RigKind::Description(d) => d.lumped().map_err(py_err)?,
            RigKind::Lumped(p) => Lumped {
                torsional_stiffness_n_m_per_rad: p.torsional_stiffness_n_m_per_rad,
                axial_stiffness_n_per_m: p.axial_stiffness_n_per_m,
                inertia_kg_m2: p.inertia_kg_m2,
                mass_kg: p.mass_kg,
            },
        };
        to_py(py, &l)
    }

    /// Lumped physical parameters at the operating point (SI, unit-suffixed keys).
    fn physical<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.physical_params()?)
    }

    /// Steady state at the operating point: weight, torque, depth of cut, ROP, frequencies.
    fn steady_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let phys = self.physical_params()?;
        to_py(py, &phys.steady_state().map_err(py_err)?)
    }

    /// The dimensionless groups at the operating point (ERRATA §7) as a dict.
    fn dimensionless<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.operating_params()?.0)
    }

    /// The dimensionless point at the operating point.
    fn point(&self) -> PyResult<Point> {
        Ok(Point::from_params(&self.operating_params()?.0))
    }

    /// The stability map in drilling units (`drillstab map`): `rpm` (RPM), `wob` (N), or
    /// `rop` (m/h) on the vertical axis instead of the WOB. A distributed rig gives a
    /// `DistributedMap` (WOB only, above the wear-flat weight; the file's axial boundary), its
    /// cells in the `damping` form ("exact", the default, or "high-frequency"; the CLI's
    /// `--damping`, refused for a lumped rig as by the CLI).
    #[pyo3(
        signature = (*, rpm=None, wob=None, cells=None, rop=None, axial_boundary=None, damping=None),
        text_signature = "($self, *, rpm=(20.0, 200.0), wob=(0.0, 150000.0), cells=(160, 120), rop=None, axial_boundary=None, damping=\"exact\")"
    )]
    #[allow(clippy::too_many_arguments)]
    fn map<'py>(
        &self,
        py: Python<'py>,
        rpm: Option<&Bound<'py, PyAny>>,
        wob: Option<&Bound<'py, PyAny>>,
        cells: Option<&Bound<'py, PyAny>>,
        rop: Option<&Bound<'py, PyAny>>,
        axial_boundary: Option<&str>,
        damping: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rpm = rpm.map_or(Ok((20.0, 200.0)), |r| pair(r, "rpm"))?;
        let wob = wob.map_or(Ok((0.0, 150e3)), |r| pair(r, "wob"))?;
        let rop = rop.map(|r| pair(r, "rop")).transpose()?;
        let cells = match cells {
            None => (160, 120),
            Some(c) => {
                let (nx, ny): (i64, i64) = c.extract().map_err(|_| {
                    PyTypeError::new_err("cells must be a pair (nx, ny) of integers")
                })?;
                let conv = |n: i64| {
                    usize::try_from(n).map_err(|_| {
                        value_error(format!("cells must be >= 2 in each direction, got {n}"))
                    })
                };
                (conv(nx)?, conv(ny)?)
            }
        };
        check_cells(cells.0, cells.1)?;
        if let Some(desc) = self.distributed() {
            let m = distributed::map(py, desc, rpm, wob, cells, rop, axial_boundary, damping)?;
            return Ok(Bound::new(py, m)?.into_any());
        }
        if damping.is_some() {
            return Err(value_error(
                "damping applies to the distributed model (model = \"distributed\" in the rig file, or rig.with_model(\"distributed\"))".into(),
            ));
        }
        let RigKind::Description(desc) = self.kind else {
            return Err(value_error(
                "map needs a rig description ([pipe], [collars], ...)".into(),
            ));
        };
        let axial_boundary = match axial_boundary {
            Some(name) => AxialBoundary::from_name(name).map_err(py_err)?,
            None => desc
                .operating
                .and_then(|o| o.axial_boundary)
                .unwrap_or_default(),
        };
        let spec = MapSpec {
            rpm,
            wob_n: wob,
            rop_m_per_h: rop,
            cells,
            axial_boundary,
        };
        let budget = Budget::new();
        let config = ChartConfig {
            budget: budget.clone(),
            ..ChartConfig::default()
        };
        let m = interruptible(py, &budget, || rig_map(&desc, &spec, &config))?.map_err(py_err)?;
        Ok(Bound::new(py, Map { map: m })?.into_any())
    }

    /// "lumped" or "distributed": the rig file's top-level `model` (lumped parameters are
    /// "lumped").
    #[getter]
    fn model(&self) -> &'static str {
        match &self.kind {
            RigKind::Description(d) => d.model.as_str(),
            RigKind::Lumped(_) => StringModel::Lumped.as_str(),
        }
    }

    /// The same rig with `model` "lumped" or "distributed" (the CLI's `--model`).
    fn with_model(&self, model: &str) -> PyResult<Rig> {
        let m = match model {
            "lumped" => StringModel::Lumped,
            "distributed" => StringModel::Distributed,
            other => {
                return Err(value_error(format!(
                    "model must be lumped or distributed, got {other}"
                )));
            }
        };
        match self.kind {
            RigKind::Description(mut d) => {
                d.model = m;
                Ok(Rig {
                    kind: RigKind::Description(d),
                })
            }
            RigKind::Lumped(p) if m == StringModel::Lumped => Ok(Rig {
                kind: RigKind::Lumped(p),
            }),
            RigKind::Lumped(_) => Err(value_error(
                "model distributed needs a rig description (tables [pipe], [collars], ...), not lumped parameters".into(),
            )),
        }
    }

    /// Wave speeds (m/s), travel times L/c (s), impedances (N·m·s/rad, N·s/m) of pipe and
    /// collars and the first `count` natural frequencies (Hz) of the string with a free bit,
    /// torsional and axial, fixed top and free top: the `waves` object of
    /// `drillstab convert --json` (any rig description, whatever its model).
    #[pyo3(signature = (count=4))]
    fn waves<'py>(&self, py: Python<'py>, count: i64) -> PyResult<Bound<'py, PyAny>> {
        let RigKind::Description(desc) = &self.kind else {
            return Err(value_error(
                "waves need a rig description ([pipe], [collars], ...)".into(),
            ));
        };
        distributed::waves(py, desc, count)
    }

    /// The characteristic roots at the operating point, by the rig's model: a lumped rig gives
    /// `Roots` (as `drillstab.roots(rig)`, with `axial_boundary` as the CLI's flag), a
    /// distributed one `DistributedRoots` of the closed loop in the `damping` form ("exact",
    /// the default: roots continued from the quasi-polynomial's and counted on the exact
    /// closed loop, the quasi-polynomial's answer beside them in `high_frequency`; or
    /// "high-frequency": the quasi-polynomial alone); `exact_damping` (the exact form) also
    /// pairs each high-frequency root with the exact root it was continued to;
    /// `axial_boundary` replaces the file's `operating.axial_boundary`. `count` limits the
    /// list, `floor` lists every root right of Re λ = floor (λ in units of ω_T for both
    /// models). `damping` and `exact_damping` are refused for a lumped rig, as by the CLI.
    #[pyo3(
        signature = (*, count=None, floor=None, exact_damping=false, axial_boundary=None, damping=None),
        text_signature = "($self, *, count=None, floor=None, exact_damping=False, axial_boundary=None, damping=\"exact\")"
    )]
    fn roots<'py>(
        &self,
        py: Python<'py>,
        count: Option<i64>,
        floor: Option<f64>,
        exact_damping: bool,
        axial_boundary: Option<&str>,
        damping: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(desc) = self.distributed() {
            let r = distributed::roots(
                py,
                desc,
                count,
                floor,
                damping,
                exact_damping,
                axial_boundary,
            )?;
            return Ok(Bound::new(py, r)?.into_any());
        }
        if damping.is_some() {
            return Err(value_error(
                "damping applies to the distributed model (model = \"distributed\" in the rig file, or rig.with_model(\"distributed\"))".into(),
            ));
        }
        if exact_damping {
            return Err(value_error(
                "exact_damping applies to the distributed model (model = \"distributed\" in the rig file, or rig.with_model(\"distributed\"))".into(),
            ));
        }
        self.refuse_controlled_top("roots")?;
        let cfg = spectrum_config(count, floor)?;
        let p = self.operating_params()?.0;
        let p = AxialBoundary::from_name(axial_boundary.unwrap_or("feed"))
            .and_then(|b| b.linearised(&p))
            .map_err(py_err)?;
        let r = py.detach(|| roots_of(&p, &cfg, count)).map_err(py_err)?;
        Ok(Bound::new(py, r)?.into_any())
    }

    /// Every change of stability along one parameter, by the rig's model. Lumped: `vary` one
    /// of omega, psi, kappa, nu, ca, ct (dimensionless; the list of `drillstab.critical(rig,
    /// ...)`). Distributed: `vary` one of rpm (RPM), wob (N), top_reflection,
    /// torsional_damping_per_s, axial_damping_per_s (1/s), `scan` points (default 65) before
    /// bisection; returns the CLI's `critical --config --json` dict (`critical`: value, bracket,
    /// before and after as (verdict, count); `first_instability`: the first change from
    /// stable, or None; `damping`: the form bisected, "exact" by default (the exact closed
    /// loop's count) or "high-frequency" (the quasi-polynomial's), refused for a lumped rig as
    /// by the CLI).
    #[pyo3(
        signature = (*, vary, start, stop, scan=None, mode="all", damping=None),
        text_signature = "($self, *, vary, start, stop, scan=None, mode=\"all\", damping=\"exact\")"
    )]
    fn critical<'py>(
        slf: &Bound<'py, Self>,
        vary: &str,
        start: f64,
        stop: f64,
        scan: Option<i64>,
        mode: &str,
        damping: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        if let Some(desc) = slf.get().distributed() {
            return distributed::critical(py, desc, vary, start, stop, scan, mode, damping);
        }
        if damping.is_some() {
            return Err(value_error(
                "damping applies to the distributed model (model = \"distributed\" in the rig file, or rig.with_model(\"distributed\"))".into(),
            ));
        }
        if scan.is_some() {
            return Err(value_error(
                "scan applies to the distributed model (the lumped crossings are traced, not scanned)".into(),
            ));
        }
        slf.get().refuse_controlled_top("critical")?;
        critical(
            py,
            Some(slf.as_any()),
            vary,
            start,
            stop,
            mode,
            None,
            None,
            None,
            None,
            None,
            None,
            None,
        )
    }

    /// The nonlinear model in time, by the rig's model. Lumped: `drillstab.simulate(rig,
    /// duration=..., perturb=...)` (`Simulation`, τ = ω_T t). Distributed: the wave string
    /// (`DistributedSimulation`, SI) for `seconds` (s), or `duration` τ of the lumped ω_T
    /// (`duration / omega_T` s), with time step `time_step` (s; default the shortest section
    /// travel time over 64); `perturb` is the initial bit offset over the steady depth of cut
    /// d₀; `axial_boundary` replaces the file's.
    #[pyo3(signature = (*, duration=200.0, perturb=1e-6, seconds=None, time_step=None, axial_boundary=None))]
    fn simulate<'py>(
        slf: &Bound<'py, Self>,
        duration: f64,
        perturb: f64,
        seconds: Option<f64>,
        time_step: Option<f64>,
        axial_boundary: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        if let Some(desc) = slf.get().distributed() {
            let run = distributed::simulate(
                py,
                desc,
                seconds,
                duration,
                time_step,
                perturb,
                axial_boundary,
            )?;
            return Ok(Bound::new(py, run)?.into_any());
        }
        if seconds.is_some() || time_step.is_some() {
            return Err(value_error(
                "seconds and time_step apply to the distributed model only (a rig file with model = \"distributed\", or rig.with_model(\"distributed\")); the lumped run's length is duration in tau = omega_T t".into(),
            ));
        }
        slf.get().refuse_controlled_top("simulate")?;
        if axial_boundary.is_some() {
            return Err(value_error(
                "axial_boundary applies to the distributed run here (the lumped rig.simulate uses the feed model, as drillstab.simulate(rig))".into(),
            ));
        }
        let run = simulate(
            py,
            Some(slf.as_any()),
            duration,
            perturb,
            Some(drillstab::simulate::DEFAULT_ENERGY_TARGET),
            None,
            None,
            None,
            None,
            None,
            None,
            None,
            None,
            None,
        )?;
        Ok(Bound::new(py, run)?.into_any())
    }

    fn __repr__(&self) -> String {
        match &self.kind {
            RigKind::Description(d) => format!(
                "Rig({}: pipe {} m, collars {} m, bit a = {} m, N = {})",
                d.model.as_str(),
                d.pipe.length_m,
                d.collars.length_m,
                d.bit.radius_m,
                d.bit.blades
            ),
            RigKind::Lumped(p) => format!(
                "Rig(lumped: k_T = {} N·m/rad, I = {} kg·m², k_A = {} N/m, m = {} kg)",
                p.torsional_stiffness_n_m_per_rad,
                p.inertia_kg_m2,
                p.axial_stiffness_n_per_m,
                p.mass_kg
            ),
        }
    }
}

/// A rig's stability map in drilling units: RPM horizontally, WOB (kN) or ROP (m/h)
/// vertically; the arrays of `Chart` plus the operating point and its margins.
#[pyclass(frozen, module = "drillstab")]
pub struct Map {
    map: RigMap,
}

#[pymethods]
impl Map {
    /// Cell centres in RPM.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a = self.map.display.x;
        PyArray1::from_iter(py, (0..a.cells).map(|i| a.centre(i)))
    }
    /// Cell centres in kN (WOB map) or m/h (ROP map).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a = self.map.display.y;
        PyArray1::from_iter(py, (0..a.cells).map(|i| a.centre(i)))
    }
    /// "weight_on_bit" or "rate_of_penetration".
    #[getter]
    fn vertical(&self) -> &'static str {
        match self.map.vertical {
            Vertical::WeightOnBit => "weight_on_bit",
            Vertical::RateOfPenetration => "rate_of_penetration",
        }
    }
    /// Unstable roots per cell, shape (len(y), len(x)); −1 where undetermined.
    #[getter]
    fn unstable_count<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        self.display().unstable_count(py)
    }
    /// "stable", "unstable" or "undetermined" per cell.
    #[getter]
    fn verdict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.display().verdict(py)
    }
    /// Boundary curves in drilling units (x in RPM, y in kN or m/h).
    #[getter]
    fn curves<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        curves_list(py, &self.map.display)
    }
    /// Cells where the grid count and the curves disagree.
    #[getter]
    fn undetermined(&self) -> usize {
        self.map.display.disagreements
    }
    /// The dimensionless chart (Ω and Ψ, or Ω and ΨΩ).
    #[getter]
    fn chart(&self) -> Chart {
        Chart {
            chart: self.map.chart.clone(),
        }
    }
    /// The operating point (rpm, weight_on_bit_kn, rate_of_penetration_m_per_h, verdict,
    /// dimensionless, margin) as the CLI's JSON `operating_point`, or None.
    #[getter]
    fn operating_point<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.map.operating)
    }
    /// Distances to the nearest boundary from the operating point (kN and RPM), or None.
    #[getter]
    fn margins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.map.operating.map(|o| o.margin))
    }
    /// The wear-flat weight W_f = σaNℓ (N): no cutting below it.
    #[getter]
    fn friction_weight_n(&self) -> f64 {
        self.map.friction_weight_n
    }
    /// ROP iso-lines (m/h, WOB map) or WOB iso-lines (kN, ROP map): dicts with `value` and
    /// arrays `x` (RPM), `y`.
    #[getter]
    fn iso_lines<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .map
            .iso_lines
            .iter()
            .map(|l| {
                let d = PyDict::new(py);
                d.set_item("value", l.value)?;
                d.set_item("x", PyArray1::from_iter(py, l.points.iter().map(|p| p.0)))?;
                d.set_item("y", PyArray1::from_iter(py, l.points.iter().map(|p| p.1)))?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }
    /// With a controlled `[top_drive]`: its stick-slip onset across the map (dict: controller,
    /// top_drive, rpm, wob_kn (None where no torsional crossing), operating_rpm,
    /// operating_wob_kn), or None. The shading stays the rigid top's; the operating point's
    /// verdict and margins are then the controlled system's (margins to this onset).
    #[getter]
    fn top_drive_onset<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.map.top_drive_onset)
    }
    /// The CLI's `map --json` object (chart_dimensionless, operating_point, friction_weight_kn,
    /// and `controllers` with the rig's own top drive when it is controlled).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = serde_json::json!({
            "chart_dimensionless": self.map.chart,
            "operating_point": self.map.operating,
            "friction_weight_kn": self.map.friction_weight_n / 1e3,
        });
        if let Some(line) = &self.map.top_drive_onset {
            v["controllers"] = serde_json::json!([line]);
        }
        json_to_py(py, &v)
    }
    fn __repr__(&self) -> String {
        let c = &self.map.display;
        format!(
            "Map({} x {} cells, {}, {} undetermined, operating point {})",
            c.x.cells,
            c.y.cells,
            self.vertical(),
            c.disagreements,
            self.map.operating.map_or("none", |o| o.verdict.as_str())
        )
    }
}

impl Map {
    fn display(&self) -> Chart {
        Chart {
            chart: self.map.display.clone(),
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// Native part of the `drillstab` package.
#[pymodule]
#[pyo3(name = "_drillstab")]
fn drillstab_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add_class::<Point>()?;
    m.add_class::<Roots>()?;
    m.add_class::<Chart>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<Rig>()?;
    m.add_class::<Map>()?;
    m.add_class::<DistributedRoots>()?;
    m.add_class::<DistributedMap>()?;
    m.add_class::<DistributedSimulation>()?;
    m.add_function(wrap_pyfunction!(roots, m)?)?;
    m.add_function(wrap_pyfunction!(critical, m)?)?;
    m.add_function(wrap_pyfunction!(chart, m)?)?;
    m.add_function(wrap_pyfunction!(envelope, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(roots_many, m)?)?;
    m.add_function(wrap_pyfunction!(chart_many, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_roots, m)?)?;
    Ok(())
}
