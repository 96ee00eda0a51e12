//! The distributed (wave) drill string from Python: a rig file with `model = "distributed"`
//! (`drillstab::distributed`), as the CLI's `roots`, `critical`, `map`, `simulate --config`
//! and `convert` treat it (`drillstab-cli/src/distributed.rs`, `convert.rs`).
//!
//! Damping: `roots`, `critical` and `map` answer in the exact √(s(s+k)) damping form by default
//! (`damping="exact"`, `drillstab::distributed::exact`), or for the quasi-polynomial alone
//! (`damping="high-frequency"`), as the CLI's `--damping`.
//!
//! Units: the closed loop's roots λ are in units of ω_T, the rig's lumped torsional frequency
//! (time unit t_u = 1/ω_T s, the CLI's `time_unit_s`), so that they compare directly with the
//! lumped model's; everything else is SI with the unit in the name.

use super::{
    Column, columns, interruptible, json, json_to_py, named_column, py_err, to_py, value_error,
    variant_name,
};
use drillstab::Budget;
use drillstab::distributed::DampingForm;
use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::DistributedModel;
use drillstab::distributed::map::{DistributedMap as LibMap, DistributedMapSpec, distributed_map};
use drillstab::distributed::simulate::{
    WaveEnergy, WaveMeasures, WaveProblem, WaveSimConfig, WaveStop, simulate_waves, wave_measures,
};
use drillstab::distributed::top_drive::rig_top_drive;
use drillstab::params::AxialBoundary;
use drillstab::params::rig::{Operating, RigDescription};
use drillstab::quasi::QuasiPolynomial;
use drillstab::quasi::chart::{Critical, CriticalConfig, critical_values_by, critical_values_of};
use drillstab::quasi::roots::{QuasiConfig, QuasiSpectrum, quasi_spectrum};
use drillstab::spectrum::{Root, Verdict};
use num_complex::Complex64;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyList;
use serde::Serialize;
use serde_json::Value;

/// 1/ω_T of the rig's lumped model (s): the time unit of λ.
fn time_unit(rig: &RigDescription) -> PyResult<f64> {
    Ok(1.0 / rig.torsional_frequency().map_err(py_err)?)
}

/// The operating point with `axial_boundary` ("feed" or "hook_load") over the file's, if
/// given (the CLI's `--axial-boundary`).
fn operating(rig: &RigDescription, axial: Option<&str>) -> PyResult<Option<Operating>> {
    let Some(mut op) = rig.operating else {
        return Ok(None);
    };
    if let Some(name) = axial {
        op.axial_boundary = Some(AxialBoundary::from_name(name).map_err(py_err)?);
    }
    Ok(Some(op))
}

/// The damping form of `damping` ("exact", the default, or "high-frequency") and
/// `exact_damping` (the same as "exact"): the CLI's `damping_form` of `--damping` and
/// `--exact-damping`, its message for a bad name.
pub fn damping_form(name: Option<&str>, exact_damping: bool) -> PyResult<DampingForm> {
    let form = match name {
        None | Some("exact") => DampingForm::Exact,
        Some("high-frequency" | "high_frequency") => DampingForm::HighFrequency,
        Some(other) => {
            return Err(value_error(format!(
                "damping must be exact or high-frequency, got {other}"
            )));
        }
    };
    if exact_damping && form != DampingForm::Exact {
        return Err(value_error(
            "exact_damping=True and damping=\"high-frequency\" contradict each other: keep one"
                .into(),
        ));
    }
    Ok(form)
}

/// The top drive on the string's top as the CLI's JSON `top_drive` (None: the
/// `[distributed] top_reflection` top).
fn top_drive_json(rig: &RigDescription) -> PyResult<Option<Value>> {
    Ok(rig_top_drive(rig, None).map_err(py_err)?.map(|t| json(&t)))
}

// ---------------------------------------------------------------------------------------------
// waves (`convert`)

/// Wave speeds, travel times, impedances and natural frequencies of a rig's sections (the
/// `waves` object of `drillstab convert --json`).
pub fn waves<'py>(
    py: Python<'py>,
    rig: &RigDescription,
    count: i64,
) -> PyResult<Bound<'py, PyAny>> {
    if count < 1 {
        return Err(value_error(format!("count must be >= 1, got {count}")));
    }
    let count = usize::try_from(count).unwrap_or(usize::MAX);
    let w = py
        .detach(|| drillstab::distributed::rig_waves(rig, count))
        .map_err(py_err)?;
    to_py(py, &w)
}

// ---------------------------------------------------------------------------------------------
// roots

/// The closed loop's characteristic roots (λ in units of ω_T) and the verdict, in the exact
/// damping form (`drillstab::distributed::exact`: roots continued from the quasi-polynomial's,
/// counted on the exact closed loop) or the high-frequency one (the quasi-polynomial D̂(λ) of
/// `drillstab::distributed::linear` alone): the object of
/// `drillstab roots --config rig.toml --json [--damping FORM]` for a distributed rig.
#[pyclass(frozen, module = "drillstab")]
pub struct DistributedRoots {
    /// The damping form's spectrum (its roots, count, verdict and notes).
    spectrum: QuasiSpectrum,
    shown: usize,
    degree: usize,
    neutral: bool,
    delays: Vec<f64>,
    delay_shift: f64,
    time_unit_s: f64,
    damping: DampingForm,
    /// In the exact form: the quasi-polynomial's own spectrum to the same floor.
    high_frequency: Option<QuasiSpectrum>,
    /// With `exact_damping=True`: the exact root each of `high_frequency.roots` was continued
    /// to (`None` where the continuation failed).
    continued: Option<Vec<Option<Complex64>>>,
    top_drive: Option<Value>,
}

#[derive(Serialize)]
struct ExactRoot {
    re: f64,
    im: f64,
}

/// The CLI's `HighFrequencyJson`: the quasi-polynomial's answer beside the exact form's.
#[derive(Serialize)]
struct HighFrequencyJson<'a> {
    verdict: &'static str,
    unstable_count: Option<usize>,
    spectral_abscissa: Option<f64>,
    complete: bool,
    roots: &'a [Root],
}

/// The CLI's JSON (`roots.rs`: `QuasiJson` flattened with `ModelJson`).
#[derive(Serialize)]
struct RootsJson<'a> {
    verdict: &'static str,
    spectral_abscissa: Option<f64>,
    unstable_count: Option<usize>,
    spectral_unstable_count: Option<usize>,
    zero_deflated: bool,
    essential_abscissa: Option<f64>,
    essential_method: drillstab::quasi::EssentialMethod,
    strong_abscissa: Option<f64>,
    neutral: bool,
    degree: usize,
    delays: &'a [f64],
    delay_shift: f64,
    roots: &'a [Root],
    floor: f64,
    complete: bool,
    count_right_of_floor: Option<usize>,
    notes: &'a [String],
    parameters: std::collections::BTreeMap<String, f64>,
    model: &'static str,
    time_unit_s: f64,
    damping: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    high_frequency: Option<HighFrequencyJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    exact_damping_roots: Option<Vec<Option<ExactRoot>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    top_drive: Option<&'a Value>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl DistributedRoots {
    fn shown(&self) -> &[Root] {
        &self.spectrum.roots[..self.shown]
    }
    fn high_frequency_json(&self) -> Option<HighFrequencyJson<'_>> {
        self.high_frequency.as_ref().map(|hf| HighFrequencyJson {
            verdict: hf.verdict.as_str(),
            unstable_count: hf.unstable_count,
            spectral_abscissa: finite(hf.spectral_abscissa),
            complete: hf.complete,
            roots: &hf.roots,
        })
    }
}

#[pymethods]
impl DistributedRoots {
    /// λ = s·t_u (dimensionless, in units of ω_T) of the damping form (`damping`), complex128,
    /// by decreasing real part (conjugates both listed; λ = 0 deflated).
    #[getter]
    fn roots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.lambda()))
    }
    /// s = λ/t_u (1/s): Re s the growth rate (1/s), Im s the angular frequency (rad/s).
    #[getter]
    fn roots_per_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        let t_u = self.time_unit_s;
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.lambda() / t_u))
    }
    /// Relative residual of each root after Newton (on D̂, or on the exact closed loop).
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.residual))
    }
    /// 1, or 2 where the derivative nearly vanishes too (a hint).
    #[getter]
    fn multiplicities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(py, self.shown().iter().map(|r| r.multiplicity as i64))
    }
    /// "exact" or "high_frequency": the damping form of `roots`, the count and the verdict
    /// (the CLI JSON's `damping`).
    #[getter]
    fn damping(&self) -> &'static str {
        self.damping.as_str()
    }
    /// In the exact form: the quasi-polynomial's own answer to the same floor as a dict
    /// (verdict, unstable_count, spectral_abscissa, complete, roots: the CLI JSON's
    /// `high_frequency`); None in the high-frequency form.
    #[getter]
    fn high_frequency<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.high_frequency_json() {
            Some(j) => to_py(py, &j),
            None => Ok(py.None().into_bound(py)),
        }
    }
    /// In the exact form: the quasi-polynomial's roots (units of ω_T), every one right of the
    /// floor (not limited by `count`, as the CLI JSON's `high_frequency.roots`); else None.
    #[getter]
    fn high_frequency_roots<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<Bound<'py, PyArray1<Complex64>>> {
        self.high_frequency
            .as_ref()
            .map(|hf| PyArray1::from_iter(py, hf.roots.iter().map(|r| r.lambda())))
    }
    /// With `exact_damping=True`: the exact-form root each of `high_frequency_roots` was
    /// continued to, paired with it (units of ω_T; NaN where the continuation failed; the CLI
    /// JSON's `exact_damping_roots`); else None.
    #[getter]
    fn exact_damping_roots<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<Complex64>>> {
        let nan = Complex64::new(f64::NAN, f64::NAN);
        self.continued
            .as_ref()
            .map(|e| PyArray1::from_iter(py, e.iter().map(|z| z.unwrap_or(nan))))
    }
    /// "stable", "unstable" or "marginal" (never "stable" when the essential spectrum is at or
    /// right of the imaginary axis).
    #[getter]
    fn verdict(&self) -> &'static str {
        self.spectrum.verdict.as_str()
    }
    /// Roots with Re λ > 0 by the argument principle (None if not counted).
    #[getter]
    fn unstable_count(&self) -> Option<usize> {
        self.spectrum.unstable_count
    }
    /// max Re λ over the listed roots and the essential spectrum (units of ω_T); NaN if none.
    #[getter]
    fn spectral_abscissa(&self) -> f64 {
        self.spectrum.spectral_abscissa
    }
    /// c_D: the vertical line the neutral spectrum accumulates along (units of ω_T; −inf when
    /// retarded; the same in both damping forms).
    #[getter]
    fn essential_abscissa(&self) -> f64 {
        self.spectrum.essential.abscissa
    }
    /// Every root right of this floor is listed (when `complete`), units of ω_T.
    #[getter]
    fn floor(&self) -> f64 {
        self.spectrum.floor
    }
    /// Whether the list matches the argument-principle count right of the floor.
    #[getter]
    fn complete(&self) -> bool {
        self.spectrum.complete
    }
    /// Whether the quasi-polynomial is neutral (delayed terms on the highest power of λ).
    #[getter]
    fn neutral(&self) -> bool {
        self.neutral
    }
    /// The delays of the quasi-polynomial (units of t_u): sums of section round trips 2L/c
    /// and the blade delay t_N.
    #[getter]
    fn delays<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.delays)
    }
    /// t_u = 1/ω_T (s), the time unit of λ.
    #[getter]
    fn time_unit_s(&self) -> f64 {
        self.time_unit_s
    }
    /// Why the verdict is marginal or the list incomplete, and what c_D implies.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.spectrum.notes.clone()
    }
    /// The top drive on the string's top as a dict (None: `[distributed] top_reflection`).
    #[getter]
    fn top_drive<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.top_drive.as_ref().unwrap_or(&Value::Null))
    }
    /// The CLI's `drillstab roots --config rig.toml --json` object (with the same options).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.spectrum;
        to_py(
            py,
            &RootsJson {
                verdict: s.verdict.as_str(),
                spectral_abscissa: finite(s.spectral_abscissa),
                unstable_count: s.unstable_count,
                spectral_unstable_count: s.spectral_unstable_count,
                zero_deflated: s.zero_deflated,
                essential_abscissa: finite(s.essential.abscissa),
                essential_method: s.essential.method,
                strong_abscissa: finite(s.essential.strong_abscissa),
                neutral: self.neutral,
                degree: self.degree,
                delays: &self.delays,
                delay_shift: self.delay_shift,
                roots: self.shown(),
                floor: s.floor,
                complete: s.complete,
                count_right_of_floor: s.count_right_of_floor,
                notes: &s.notes,
                parameters: Default::default(),
                model: "distributed",
                time_unit_s: self.time_unit_s,
                damping: self.damping.as_str(),
                // as the CLI: every high-frequency root and its continuation, not only the
                // `count` listed
                high_frequency: self.high_frequency_json(),
                exact_damping_roots: self.continued.as_ref().map(|e| {
                    e.iter()
                        .map(|z| z.map(|z| ExactRoot { re: z.re, im: z.im }))
                        .collect()
                }),
                top_drive: self.top_drive.as_ref(),
            },
        )
    }
    fn __len__(&self) -> usize {
        self.shown
    }
    fn __repr__(&self) -> String {
        format!(
            "DistributedRoots(damping={:?}, verdict={:?}, unstable_count={}, spectral_abscissa={:e}, essential_abscissa={:e}, {} roots)",
            self.damping(),
            self.verdict(),
            self.spectrum
                .unstable_count
                .map_or("None".to_string(), |c| c.to_string()),
            self.spectrum.spectral_abscissa,
            self.spectrum.essential.abscissa,
            self.shown
        )
    }
}

/// `roots --config [--damping FORM] [--exact-damping]` of a distributed rig.
#[allow(clippy::too_many_arguments)]
pub fn roots(
    py: Python<'_>,
    rig: &RigDescription,
    count: Option<i64>,
    floor: Option<f64>,
    damping: Option<&str>,
    exact_damping: bool,
    axial_boundary: Option<&str>,
) -> PyResult<DistributedRoots> {
    // the lumped `roots`' checks of count and floor (the CLI's messages)
    super::spectrum_config(count, floor)?;
    let form = damping_form(damping, exact_damping)?;
    let op = operating(rig, axial_boundary)?;
    let model = DistributedModel::from_rig(rig, op).map_err(py_err)?;
    let t_u = time_unit(rig)?;
    let top_drive = top_drive_json(rig)?;
    let budget = Budget::new();
    let cfg = QuasiConfig {
        floor,
        budget: budget.clone(),
        ..QuasiConfig::default()
    };
    // as the CLI: the quasi-polynomial of the exact loop in both forms
    let work = || -> drillstab::Result<_> {
        let exact = ExactLoop::new(&model, t_u, None)?;
        let qp = exact.quasi_polynomial().clone();
        Ok(match form {
            DampingForm::HighFrequency => {
                let s = quasi_spectrum(&qp, &cfg)?;
                (qp, s, None, None)
            }
            DampingForm::Exact => {
                let s = exact.spectrum(&cfg)?;
                let continued = exact_damping.then_some(s.continued);
                (qp, s.exact, Some(s.high_frequency), continued)
            }
        })
    };
    let (qp, spectrum, high_frequency, continued): (QuasiPolynomial, QuasiSpectrum, _, _) =
        interruptible(py, &budget, work)?.map_err(py_err)?;
    let shown = count
        .map_or(usize::MAX, |k| usize::try_from(k).unwrap_or(usize::MAX))
        .min(spectrum.roots.len());
    Ok(DistributedRoots {
        shown,
        degree: qp.degree(),
        neutral: qp.is_neutral(),
        delays: qp.terms().iter().map(|t| t.delay).collect(),
        delay_shift: qp.shift(),
        spectrum,
        time_unit_s: t_u,
        damping: form,
        high_frequency,
        continued,
        top_drive,
    })
}

// ---------------------------------------------------------------------------------------------
// critical

/// `critical --config --vary NAME [--damping FORM]` of a distributed rig: the CLI's JSON
/// object. The exact form bisects the exact closed loop's own count
/// (`ExactLoop::stability`), the high-frequency form the quasi-polynomial's.
#[allow(clippy::too_many_arguments)]
pub fn critical<'py>(
    py: Python<'py>,
    rig: &RigDescription,
    vary: &str,
    start: f64,
    stop: f64,
    scan: Option<i64>,
    mode: &str,
    damping: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    if !drillstab::distributed::VARY.contains(&vary) {
        return Err(value_error(format!(
            "vary must be one of {} for the distributed model, got {vary}",
            drillstab::distributed::VARY.join(", ")
        )));
    }
    if mode != "all" {
        return Err(value_error(
            "mode applies to the lumped model, not to the distributed one".into(),
        ));
    }
    let form = damping_form(damping, false)?;
    let scan = scan.unwrap_or(65);
    if scan < 2 {
        return Err(value_error(format!("scan must be >= 2, got {scan}")));
    }
    let scan = usize::try_from(scan).unwrap_or(usize::MAX);
    let t_u = time_unit(rig)?;
    let family = |v: f64| -> drillstab::Result<QuasiPolynomial> {
        let r = drillstab::distributed::varied(rig, vary, v)?;
        DistributedModel::from_rig(&r, None)?.quasi_polynomial(t_u)
    };
    let budget = Budget::new();
    let config = CriticalConfig {
        scan,
        budget: budget.clone(),
        ..CriticalConfig::default()
    };
    let found: Vec<Critical> = interruptible(py, &budget, || -> drillstab::Result<_> {
        family(start)?;
        match form {
            DampingForm::HighFrequency => critical_values_of(&family, vary, start, stop, &config),
            DampingForm::Exact => {
                let state = |v: f64| {
                    let r = drillstab::distributed::varied(rig, vary, v)?;
                    let m = DistributedModel::from_rig(&r, None)?;
                    ExactLoop::new(&m, t_u, None)?
                        .stability(config.marginal_tolerance, &config.budget.silent())
                };
                critical_values_by(&state, vary, start, stop, &config)
            }
        }
    })?
    .map_err(py_err)?;
    let first = found
        .iter()
        .find(|c| c.before.0 == Verdict::Stable)
        .map(|c| c.value);
    let v = serde_json::json!({
        "model": "distributed",
        "time_unit_s": t_u,
        "damping": form.as_str(),
        "parameter": vary,
        "from": start,
        "to": stop,
        "scan": scan,
        "critical": found,
        "first_instability": first,
    });
    json_to_py(py, &v)
}

// ---------------------------------------------------------------------------------------------
// map

/// The distributed string's stability map over RPM × WOB: each cell's verdict and count
/// right of 0 from the closed loop, in the exact damping form (the default) or the
/// quasi-polynomial's high-frequency one (not a rescaled dimensionless chart).
#[pyclass(frozen, module = "drillstab")]
pub struct DistributedMap {
    map: LibMap,
    top_drive: Option<Value>,
}

impl DistributedMap {
    fn grid<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        f: impl Fn(usize) -> T,
    ) -> PyResult<Bound<'py, PyArray2<T>>> {
        let (nx, ny) = (self.map.rpm.len(), self.map.wob_n.len());
        let flat: Vec<T> = (0..nx * ny).map(f).collect();
        PyArray1::from_vec(py, flat).reshape([ny, nx])
    }
}

#[pymethods]
impl DistributedMap {
    /// Cell centres in RPM.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.map.rpm)
    }
    /// Cell centres in kN (the lumped `Map.y`'s unit).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.map.wob_n.iter().map(|w| w / 1e3))
    }
    /// Cell centres in N.
    #[getter]
    fn wob_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.map.wob_n)
    }
    /// "weight_on_bit" (the distributed map has no ROP axis).
    #[getter]
    fn vertical(&self) -> &'static str {
        "weight_on_bit"
    }
    /// Roots right of 0 per cell, shape (len(y), len(x)); −1 where not counted (marginal).
    #[getter]
    fn unstable_count<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        self.grid(py, |k| self.map.counts[k].map_or(-1, |c| c as i64))
    }
    /// "stable", "unstable" or "marginal" per cell, shape (len(y), len(x)).
    #[getter]
    fn verdict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let nx = self.map.rpm.len();
        let rows = self
            .map
            .states
            .chunks(nx.max(1))
            .map(|row| PyList::new(py, row.iter().map(|v| v.as_str())))
            .collect::<PyResult<Vec<_>>>()?;
        py.import("numpy")?
            .call_method1("array", (PyList::new(py, rows)?,))
    }
    /// Marginal cells (essential spectrum on the axis, or a count that failed).
    #[getter]
    fn undetermined(&self) -> usize {
        self.map
            .states
            .iter()
            .filter(|s| **s == Verdict::Marginal)
            .count()
    }
    /// c_D of the string (the same in every cell), in units of ω_T.
    #[getter]
    fn essential_abscissa(&self) -> f64 {
        self.map.essential_abscissa
    }
    /// t_u = 1/ω_T (s), the time unit of λ.
    #[getter]
    fn time_unit_s(&self) -> f64 {
        self.map.time_unit_s
    }
    /// "exact" or "high_frequency": the damping form of the cells (the CLI JSON's
    /// `map.damping`).
    #[getter]
    fn damping(&self) -> &'static str {
        self.map.damping.as_str()
    }
    /// In the exact form: the cells whose verdict or count in the high-frequency form differs
    /// (the CLI JSON's `map.high_frequency_disagreements`); None in the high-frequency form.
    #[getter]
    fn high_frequency_disagreements(&self) -> Option<usize> {
        self.map.high_frequency_disagreements
    }
    /// The top drive on the string's top as a dict (None: `[distributed] top_reflection`).
    #[getter]
    fn top_drive<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.top_drive.as_ref().unwrap_or(&Value::Null))
    }
    /// The CLI's `drillstab map --config rig.toml --json` object (`model`, `map`, and
    /// `top_drive` when the rig has a controlled one).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = serde_json::json!({ "model": "distributed", "map": self.map });
        if let Some(td) = &self.top_drive {
            v["top_drive"] = td.clone();
        }
        json_to_py(py, &v)
    }
    fn __repr__(&self) -> String {
        let count = |v: Verdict| self.map.states.iter().filter(|s| **s == v).count();
        format!(
            "DistributedMap({} x {} cells, damping={:?}, {} stable, {} unstable, {} marginal, c_D = {:e})",
            self.map.rpm.len(),
            self.map.wob_n.len(),
            self.damping(),
            count(Verdict::Stable),
            count(Verdict::Unstable),
            count(Verdict::Marginal),
            self.map.essential_abscissa
        )
    }
}

/// `map --config [--damping FORM]` of a distributed rig (`rop` and `axial_boundary` refused as
/// by the CLI).
#[allow(clippy::too_many_arguments)]
pub fn map(
    py: Python<'_>,
    rig: &RigDescription,
    rpm: (f64, f64),
    wob: (f64, f64),
    cells: (usize, usize),
    rop: Option<(f64, f64)>,
    axial_boundary: Option<&str>,
    damping: Option<&str>,
) -> PyResult<DistributedMap> {
    if rop.is_some() {
        return Err(value_error(
            "rop is not available for the distributed model (map over wob)".into(),
        ));
    }
    if axial_boundary.is_some() {
        return Err(value_error(
            "axial_boundary: the distributed map takes the rig file's operating.axial_boundary"
                .into(),
        ));
    }
    let form = damping_form(damping, false)?;
    let budget = Budget::new();
    let spec = DistributedMapSpec {
        rpm,
        wob_n: wob,
        cells,
        marginal_tolerance: 1e-9,
        damping: form,
        budget: budget.clone(),
    };
    let top_drive = top_drive_json(rig)?;
    let m = interruptible(py, &budget, || distributed_map(rig, &spec))?.map_err(py_err)?;
    Ok(DistributedMap { map: m, top_drive })
}

// ---------------------------------------------------------------------------------------------
// simulate

/// A run of the wave string in time (method of characteristics, the exact damping form, the
/// angle-indexed bottom-hole surface, stick and lift-off): the CLI's CSV columns as arrays
/// (SI), its JSON summary's measures, energy balance and stop reason.
#[pyclass(frozen, module = "drillstab")]
pub struct DistributedSimulation {
    /// Sample columns by name (serde names of `WaveSample`).
    columns: Vec<(String, Column)>,
    /// The CLI's JSON summary.
    summary: Value,
    measures: Value,
    stop: Value,
    events: Value,
    energy: Value,
}

/// The CLI's JSON summary (`distributed.rs::simulate`).
#[derive(Serialize)]
struct Summary<'a> {
    model: &'static str,
    #[serde(flatten)]
    measures: &'a WaveMeasures,
    stop: &'a WaveStop,
    duration_s: f64,
    time_step_s: f64,
    steps: usize,
    events: usize,
    torsional_cells: Vec<usize>,
    axial_cells: Option<Vec<usize>>,
    travel_time_error: f64,
    rotary_speed_rad_per_s: f64,
    steady_depth_m: f64,
    torsional_period_s: f64,
    energy: WaveEnergy,
    energy_residual: f64,
}

#[pymethods]
impl DistributedSimulation {
    /// Time of each sample (s).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.column(py, "t")
    }
    /// Column names (the CLI CSV's header, with `t` for its `t_s`).
    #[getter]
    fn column_names(&self) -> Vec<String> {
        self.columns.iter().map(|(k, _)| k.clone()).collect()
    }
    /// One column by name (also an attribute: `run.bit_speed`).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        named_column(py, &self.columns, name, None)
    }
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        named_column(py, &self.columns, name, Some("DistributedSimulation"))
    }
    /// SSI, speed drop, stick and off-bottom fractions, stick-slip period (s), event counts,
    /// bit-speed range (over Ω₀), mean torques (N·m) and weight (N) over the second half.
    #[getter]
    fn measures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.measures)
    }
    /// "finished" or "stalled".
    #[getter]
    fn stop(&self) -> String {
        variant_name(&self.stop)
    }
    /// The CLI JSON's `stop` value (`{"stalled": {"onset": s, "decided": s}}` for a stall).
    #[getter]
    fn stop_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.stop)
    }
    /// Events as dicts: `time` (s) and `kind` (stick_start, stick_end, lift_off, landing, …).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.events)
    }
    /// The energy balance (J): stored_start, stored_end, top_work, bit_work, damping_loss.
    #[getter]
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.energy)
    }
    /// |stored_end − stored_start − top_work + bit_work + damping_loss| over the largest term.
    #[getter]
    fn energy_residual(&self) -> f64 {
        self.summary["energy_residual"].as_f64().unwrap_or(f64::NAN)
    }
    /// Time steps taken.
    #[getter]
    fn steps(&self) -> usize {
        self.summary["steps"].as_u64().unwrap_or(0) as usize
    }
    /// The time step Δt (s).
    #[getter]
    fn time_step_s(&self) -> f64 {
        self.summary["time_step_s"].as_f64().unwrap_or(f64::NAN)
    }
    /// The fixed-top torsional fundamental period of the string (s), free bit.
    #[getter]
    fn torsional_period_s(&self) -> f64 {
        self.summary["torsional_period_s"]
            .as_f64()
            .unwrap_or(f64::NAN)
    }
    /// Ω₀ (rad/s).
    #[getter]
    fn rotary_speed_rad_per_s(&self) -> f64 {
        self.summary["rotary_speed_rad_per_s"]
            .as_f64()
            .unwrap_or(f64::NAN)
    }
    /// The CLI's `drillstab simulate --config rig.toml --json` object (`events` is the count).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.summary)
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
            "energy",
            "energy_residual",
            "steps",
            "time_step_s",
            "torsional_period_s",
            "rotary_speed_rad_per_s",
            "to_dict",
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
        format!(
            "DistributedSimulation({n} samples, stop={:?}, energy_residual={:e})",
            self.stop(),
            self.energy_residual()
        )
    }
}

/// `simulate --config` of a distributed rig: `seconds` (s) or `duration` (τ = ω_T t of the
/// rig's lumped model), `time_step` (s), `perturb` (initial bit offset over d₀).
pub fn simulate(
    py: Python<'_>,
    rig: &RigDescription,
    seconds: Option<f64>,
    duration: f64,
    time_step: Option<f64>,
    perturb: f64,
    axial_boundary: Option<&str>,
) -> PyResult<DistributedSimulation> {
    if let Some(td) = rig.top_drive {
        if td.controller == drillstab::top_drive::Tuning::ZTorque {
            return Err(value_error(
                "top_drive.controller: the distributed simulation takes a PI top drive (stiff, soft_torque, soft_speed), not z_torque yet (use rig.with_model(\"lumped\"))".into(),
            ));
        }
        if td.torque_limit_n_m.is_some() {
            return Err(value_error(
                "top_drive.torque_limit_n_m: the distributed simulation has no motor torque limit yet (remove it, or use rig.with_model(\"lumped\"))".into(),
            ));
        }
    }
    let op = operating(rig, axial_boundary)?;
    let problem = WaveProblem::from_rig(rig, op).map_err(py_err)?;
    let t_u = time_unit(rig)?;
    let seconds = seconds.unwrap_or(duration * t_u);
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(value_error(format!(
            "the distributed run's duration must be finite and > 0 s, got {seconds} s (seconds, or duration {duration} tau at omega_T = {:.6} rad/s)",
            1.0 / t_u
        )));
    }
    let budget = Budget::new();
    let cfg = WaveSimConfig {
        duration_s: seconds,
        time_step_s: time_step,
        depth_perturbation: perturb,
        budget: budget.clone(),
        ..WaveSimConfig::default()
    };
    let out = interruptible(py, &budget, || -> drillstab::Result<_> {
        let run = simulate_waves(&problem, &cfg)?;
        let m = wave_measures(&run);
        let g = &run.grid;
        let summary = json(&Summary {
            model: "distributed",
            measures: &m,
            stop: &run.stop,
            duration_s: run.samples.last().map_or(0.0, |s| s.t),
            time_step_s: g.time_step_s,
            steps: run.steps,
            events: run.events.len(),
            torsional_cells: g.torsional.cells.clone(),
            axial_cells: g.axial.as_ref().map(|x| x.cells.clone()),
            travel_time_error: g
                .torsional
                .travel_time_error
                .max(g.axial.as_ref().map_or(0.0, |x| x.travel_time_error)),
            rotary_speed_rad_per_s: run.rotary_speed_rad_per_s,
            steady_depth_m: run.steady_depth_m,
            torsional_period_s: run.torsional_period_s,
            energy: run.energy,
            energy_residual: run.energy.relative_residual(),
        });
        Ok(DistributedSimulation {
            columns: columns(&run.samples),
            measures: json(&m),
            stop: json(&run.stop),
            events: json(&run.events),
            energy: json(&run.energy),
            summary,
        })
    })?;
    out.map_err(py_err)
}
