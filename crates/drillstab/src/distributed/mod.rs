//! The distributed (wave-equation) drill string (issue 11, part 2, linear side).
//!
//! **Physical units live here** (like `params::rig`): sections, impedances and natural
//! frequencies are in SI; the closed loop ([`linear`]) is handed to the dimensionless
//! quasi-polynomial machinery ([`crate::quasi`]) in a time unit chosen by the caller.
//!
//! ## Equations (deep_strings.md §1.1; Aarsnes & Shor 2018, eqs. 1–3)
//!
//! Each section i (top to bottom) carries torsional and axial waves. With x down the hole,
//! torque T (of the upper part on the lower), angular speed Ω, axial force F and speed V:
//!
//! ```text
//! ∂T/∂t + G J ∂Ω/∂x = 0,   ρJ ∂Ω/∂t + ∂T/∂x = −k ρJ Ω        (torsion)
//! ∂F/∂t + E A ∂V/∂x = 0,   ρA ∂V/∂t + ∂F/∂x = −k ρA V        (axial)
//! c_t = √(G/ρ), ζ_t = J√(Gρ);   c_a = √(E/ρ), Z_a = A√(Eρ)
//! ```
//!
//! k (1/s) is the distributed viscous damping rate. In the Laplace domain the section's
//! transfer matrix from its top to its bottom is (T_i = L_i/c one-way travel time)
//!
//! ```text
//! [T; Ω](bottom) = [[cosh γ, −ζ(s) sinh γ], [−sinh γ/ζ(s), cosh γ]]·[T; Ω](top)
//! γ = T_i √(s(s+k)),  ζ(s) = ζ √((s+k)/s)                (exact)
//! γ = T_i (s + k/2),  ζ(s) = ζ                           (high-frequency form)
//! ```
//!
//! The high-frequency form (an attenuation e^{−kT_i/2} per one-way travel, e^{−kT_i} per
//! round trip: A&vdW's η = e^{−kL/c}) keeps every entry an exponential polynomial, so the
//! closed loop stays a quasi-polynomial ([`linear`]). The exact form's entries cosh γ,
//! ζ(s) sinh γ = ζT(s+k) sinhc γ and sinh γ/ζ(s) = Ts sinhc γ/ζ are entire in s (even in γ, no
//! branch cut); its closed loop is counted, rooted and judged by [`exact`] (the default answer
//! of the CLI), and evaluated directly by [`transfer_matrix`] for checks. Joints: T, Ω (F, V) continuous, i.e. the matrices are
//! chained, which is the impedance jump Z̄ = ζ⁻/ζ⁺ of deep_strings.md §1.1 (eqs. 16–19).
//!
//! **Top boundary**: an impedance T(0) = −Z_top(s)·Ω(0), given as a ratio of polynomials
//! ([`Impedance`]): rigid (Z = ∞, η = 1), free (Z = 0, η = −1), the reflection coefficient η
//! of a downgoing torque wave, Z_top = ζ_top(1 + η)/(1 − η) (η = 0 matched), an inertia I s,
//! or any rational Z(s) such as a top drive with a PI controller I s + K_p + K_i/s (a
//! controller module plugs in here). The string seen from the bit is its dynamic impedance
//! T(L) = −Z_bit(s)Ω(L) ([`bit_impedance`]).
//!
//! **Natural frequencies** ([`natural_frequencies`]): roots on the imaginary axis of the
//! transfer-matrix element that must vanish at a free bit end (T(L) = 0), for a fixed, free
//! or inertial top, found by a scan and bisection of a real function of ω.

pub mod exact;
pub mod expo;
pub mod linear;
pub mod map;
pub mod simulate;
pub mod top_drive;

use crate::error::{Error, Result};
use crate::params::rig::{Material, Section};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Which wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wave {
    /// Torsional: (torque, angular speed), impedance ζ_t = J√(Gρ).
    Torsional,
    /// Axial: (force, axial speed), impedance Z_a = A√(Eρ).
    Axial,
}

/// One uniform section of the string, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveSection {
    /// Length (m).
    pub length_m: f64,
    /// Polar second moment of area J (m⁴).
    pub polar_moment_m4: f64,
    /// Cross-section area A (m²).
    pub area_m2: f64,
    /// Shear modulus G (Pa).
    pub shear_modulus_pa: f64,
    /// Young's modulus E (Pa).
    pub youngs_modulus_pa: f64,
    /// Density ρ (kg/m³).
    pub density_kg_per_m3: f64,
}

impl WaveSection {
    /// A rig section (tube of outer and inner diameter) of a material.
    pub fn tube(section: &Section, material: &Material) -> Self {
        Self {
            length_m: section.length_m,
            polar_moment_m4: section.polar_moment_m4(),
            area_m2: section.area_m2(),
            shear_modulus_pa: material.shear_modulus_pa,
            youngs_modulus_pa: material.youngs_modulus_pa,
            density_kg_per_m3: material.density_kg_per_m3,
        }
    }

    /// Check every field (> 0, finite); `name` prefixes the key in the message.
    pub fn validate(&self, name: &str) -> Result<()> {
        for (key, v) in [
            ("length_m", self.length_m),
            ("polar_moment_m4", self.polar_moment_m4),
            ("area_m2", self.area_m2),
            ("shear_modulus_pa", self.shear_modulus_pa),
            ("youngs_modulus_pa", self.youngs_modulus_pa),
            ("density_kg_per_m3", self.density_kg_per_m3),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    &format!("{name}.{key}"),
                    v,
                    "finite and > 0",
                ));
            }
        }
        Ok(())
    }

    /// The modulus of the wave: G (torsion) or E (axial).
    fn modulus(&self, wave: Wave) -> f64 {
        match wave {
            Wave::Torsional => self.shear_modulus_pa,
            Wave::Axial => self.youngs_modulus_pa,
        }
    }

    /// The section property of the wave: J (torsion) or A (axial).
    fn property(&self, wave: Wave) -> f64 {
        match wave {
            Wave::Torsional => self.polar_moment_m4,
            Wave::Axial => self.area_m2,
        }
    }

    /// Wave speed c = √(G/ρ) or √(E/ρ) (m/s).
    pub fn wave_speed(&self, wave: Wave) -> f64 {
        (self.modulus(wave) / self.density_kg_per_m3).sqrt()
    }

    /// One-way travel time L/c (s).
    pub fn travel_time(&self, wave: Wave) -> f64 {
        self.length_m / self.wave_speed(wave)
    }

    /// Characteristic impedance ζ_t = J√(Gρ) (N·m·s/rad) or Z_a = A√(Eρ) (N·s/m).
    pub fn impedance(&self, wave: Wave) -> f64 {
        self.property(wave) * (self.modulus(wave) * self.density_kg_per_m3).sqrt()
    }

    /// Static stiffness GJ/L (N·m/rad) or EA/L (N/m).
    pub fn stiffness(&self, wave: Wave) -> f64 {
        self.modulus(wave) * self.property(wave) / self.length_m
    }

    /// Rotary inertia ρJL (kg·m²) or mass ρAL (kg).
    pub fn inertia(&self, wave: Wave) -> f64 {
        self.density_kg_per_m3 * self.property(wave) * self.length_m
    }
}

/// One section equivalent at low frequency to adjacent `sections` (BHA pieces, to keep the
/// closed loop's delay combinations under [`linear::MAX_DISTRIBUTED_TERMS`]): the same total
/// length L, static compliances L/(GJ) = Σ Lᵢ/(GᵢJᵢ) and L/(EA) = Σ Lᵢ/(EᵢAᵢ), rotary
/// inertia ρJL = Σ ρᵢJᵢLᵢ and mass ρAL = Σ ρᵢAᵢLᵢ, with ρ the mass-weighted density. Its
/// one-way travel time is then √(inertia·compliance) (exact for a uniform section, an
/// approximation otherwise); the impedance jumps inside the merged part are lost.
pub fn merge_sections(sections: &[WaveSection]) -> Result<WaveSection> {
    if sections.is_empty() {
        return Err(Error::InvalidSystem(
            "merge_sections needs a section".into(),
        ));
    }
    for (i, s) in sections.iter().enumerate() {
        s.validate(&format!("section {}", i + 1))?;
    }
    let length: f64 = sections.iter().map(|s| s.length_m).sum();
    let sum = |f: &dyn Fn(&WaveSection) -> f64| sections.iter().map(f).sum::<f64>();
    let compliance_t = sum(&|s| s.length_m / (s.shear_modulus_pa * s.polar_moment_m4));
    let compliance_a = sum(&|s| s.length_m / (s.youngs_modulus_pa * s.area_m2));
    let inertia = sum(&|s| s.inertia(Wave::Torsional));
    let mass = sum(&|s| s.inertia(Wave::Axial));
    let rho = mass / sum(&|s| s.area_m2 * s.length_m);
    let j = inertia / (rho * length);
    let a = mass / (rho * length);
    Ok(WaveSection {
        length_m: length,
        polar_moment_m4: j,
        area_m2: a,
        shear_modulus_pa: length / (compliance_t * j),
        youngs_modulus_pa: length / (compliance_a * a),
        density_kg_per_m3: rho,
    })
}

/// Whether the transfer matrix uses the exact damped form or the high-frequency form
/// (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingForm {
    /// γ = T√(s(s+k)), ζ(s) = ζ√((s+k)/s).
    Exact,
    /// γ = T(s + k/2), ζ(s) = ζ (the quasi-polynomial's form).
    HighFrequency,
}

impl DampingForm {
    /// `exact` or `high_frequency` (the JSON spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            DampingForm::Exact => "exact",
            DampingForm::HighFrequency => "high_frequency",
        }
    }
}

/// The transfer matrix of one section at complex s (1/s) for damping rate k (1/s), from the
/// section's top (T, Ω) to its bottom (module doc).
pub fn transfer_matrix(
    section: &WaveSection,
    wave: Wave,
    s: Complex64,
    damping_rate: f64,
    form: DampingForm,
) -> [[Complex64; 2]; 2] {
    let t = section.travel_time(wave);
    let z0 = section.impedance(wave);
    match form {
        DampingForm::HighFrequency => {
            let gamma = t * (s + 0.5 * damping_rate);
            let (c, sh) = (gamma.cosh(), gamma.sinh());
            [[c, -z0 * sh], [-sh / z0, c]]
        }
        DampingForm::Exact => {
            // ζ(s) sinh γ = ζ T (s+k) sinhc γ and sinh γ/ζ(s) = T s sinhc γ/ζ: entire in s and
            // even in γ, so no branch of the square roots is chosen (principal roots of
            // s(s+k) and (s+k)/s taken apart disagree in sign for Re s < −k/2)
            let gamma = t * (s * (s + damping_rate)).sqrt();
            let sinhc = if gamma.norm() < 1e-4 {
                1.0 + gamma * gamma / 6.0
            } else {
                gamma.sinh() / gamma
            };
            let c = gamma.cosh();
            [
                [c, -z0 * t * (s + damping_rate) * sinhc],
                [-t * s * sinhc / z0, c],
            ]
        }
    }
}

/// A boundary impedance Z(s) = num(s)/den(s) in SI (N·m·s/rad torsional, N·s/m axial), the
/// polynomials in ascending powers of s: T(0) = −Z(s)·Ω(0) at the top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Impedance {
    /// Numerator, ascending powers of s.
    pub num: Vec<f64>,
    /// Denominator, ascending powers of s.
    pub den: Vec<f64>,
}

impl Impedance {
    /// Rigid (Ω(0) = 0; η = 1): 1/0.
    pub fn rigid() -> Self {
        Self {
            num: vec![1.0],
            den: vec![0.0],
        }
    }

    /// Free (T(0) = 0; η = −1): 0/1.
    pub fn free() -> Self {
        Self {
            num: vec![0.0],
            den: vec![1.0],
        }
    }

    /// The reflection coefficient η ∈ [−1, 1] of a downgoing torque (force) wave at a top
    /// whose first section has impedance ζ: Z = ζ(1 + η)/(1 − η) (deep_strings.md §2.1:
    /// r = (Z − ζ)/(Z + ζ)), written as ζ(1 + η)/(1 − η) so that η = 1 is rigid.
    pub fn reflection(eta: f64, zeta: f64) -> Result<Self> {
        if !(-1.0..=1.0).contains(&eta) {
            return Err(Error::invalid("top_reflection", eta, "in [-1, 1]"));
        }
        Ok(Self {
            num: vec![zeta * (1.0 + eta)],
            den: vec![1.0 - eta],
        })
    }

    /// A free inertia I (kg·m²) or mass (kg): Z = I s.
    pub fn inertia(i: f64) -> Self {
        Self {
            num: vec![0.0, i],
            den: vec![1.0],
        }
    }

    /// Z at s (infinite when the denominator vanishes).
    pub fn eval(&self, s: Complex64) -> (Complex64, Complex64) {
        let ev = |p: &[f64]| {
            p.iter()
                .rev()
                .fold(Complex64::new(0.0, 0.0), |acc, c| acc * s + c)
        };
        (ev(&self.num), ev(&self.den))
    }

    fn validate(&self, name: &str) -> Result<()> {
        let ok = |p: &[f64]| !p.is_empty() && p.iter().all(|c| c.is_finite());
        if !ok(&self.num) || !ok(&self.den) || self.num.iter().chain(&self.den).all(|c| *c == 0.0) {
            return Err(Error::InvalidSystem(format!(
                "{name}: an impedance needs finite numerator and denominator coefficients, not all zero"
            )));
        }
        Ok(())
    }
}

/// The string seen from the bit at complex s: Z_bit(s) with T(L) = −Z_bit Ω(L), the sections
/// top to bottom under the top impedance (module doc).
pub fn bit_impedance(
    sections: &[WaveSection],
    wave: Wave,
    top: &Impedance,
    damping_rate: f64,
    form: DampingForm,
    s: Complex64,
) -> Complex64 {
    let (p, q) = top.eval(s);
    // [T; Ω](0) = [−P; Q]·w
    let mut v = [-p, q];
    for sec in sections {
        let m = transfer_matrix(sec, wave, s, damping_rate, form);
        v = [
            m[0][0] * v[0] + m[0][1] * v[1],
            m[1][0] * v[0] + m[1][1] * v[1],
        ];
    }
    -v[0] / v[1]
}

/// The top of the string for [`natural_frequencies`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NaturalTop {
    /// Ω(0) = 0 (V(0) = 0).
    Fixed,
    /// T(0) = 0 (F(0) = 0).
    Free,
    /// A free inertia (kg·m²) or mass (kg), no controller.
    Inertia(f64),
}

/// Scan steps per π/Σ T_i (the phase of the chain advances by at most Σ T_i per unit ω).
const SCAN_STEPS: f64 = 64.0;

/// The first `count` natural frequencies ω > 0 (rad/s) of the lossless string with a free
/// bit end (or a bit inertia `bit_inertia` ≥ 0, kg·m² or kg) under the top `top`.
///
/// At s = iω the chain is real in (T, W = iΩ): each section maps
/// T′ = cos θ T − ζ sin θ W, W′ = (sin θ/ζ) T + cos θ W, θ = ωL/c; the top starts (1, 0)
/// (fixed), (0, 1) (free) or (−Iω, 1) (inertia), and the frequencies are the zeros of
/// T(L) − I_b ω W(L). The scan step is π/(64 Σ T_i); each sign change is bisected to
/// 1e-14 relative. A rigid-body mode at ω = 0 (free or inertial top) is not listed.
/// Two frequencies closer than the step may be missed (a double zero has no sign change).
pub fn natural_frequencies(
    sections: &[WaveSection],
    wave: Wave,
    top: NaturalTop,
    bit_inertia: f64,
    count: usize,
) -> Result<Vec<f64>> {
    if sections.is_empty() {
        return Err(Error::InvalidSystem(
            "a string needs at least one section".into(),
        ));
    }
    for (i, s) in sections.iter().enumerate() {
        s.validate(&format!("section {}", i + 1))?;
    }
    if !(bit_inertia.is_finite() && bit_inertia >= 0.0) {
        return Err(Error::invalid(
            "bit_inertia",
            bit_inertia,
            "finite and >= 0",
        ));
    }
    if let NaturalTop::Inertia(i) = top
        && !(i.is_finite() && i >= 0.0)
    {
        return Err(Error::invalid("top inertia", i, "finite and >= 0"));
    }
    if count > 10_000 {
        return Err(Error::invalid("count", count as f64, "<= 10000"));
    }
    let total: f64 = sections.iter().map(|s| s.travel_time(wave)).sum();
    if !(total.is_finite()
        && total > 0.0
        && sections
            .iter()
            .all(|s| s.impedance(wave).is_finite() && s.impedance(wave) > 0.0))
    {
        return Err(Error::InvalidSystem(format!(
            "natural frequencies: travel time {total:e} s or an impedance is not finite and positive (extreme section values)"
        )));
    }
    let f = |w: f64| {
        let (mut t, mut x) = match top {
            NaturalTop::Fixed => (1.0, 0.0),
            NaturalTop::Free => (0.0, 1.0),
            NaturalTop::Inertia(i) => (-i * w, 1.0),
        };
        for s in sections {
            let (sn, cs) = (w * s.travel_time(wave)).sin_cos();
            let z = s.impedance(wave);
            (t, x) = (cs * t - z * sn * x, sn / z * t + cs * x);
        }
        t - bit_inertia * w * x
    };
    let dw = std::f64::consts::PI / (SCAN_STEPS * total);
    let mut out = Vec::with_capacity(count);
    let mut w0 = 0.5 * dw;
    let mut f0 = f(w0);
    let limit = (count as f64 + 2.0) * SCAN_STEPS * 8.0 + 1000.0;
    let mut k = 0.0;
    while out.len() < count {
        k += 1.0;
        if k > limit {
            return Err(Error::InvalidSystem(format!(
                "natural frequencies: found {} of {count} below {:.6e} rad/s",
                out.len(),
                w0
            )));
        }
        let w1 = w0 + dw;
        let f1 = f(w1);
        if f0 == 0.0 {
            out.push(w0);
        } else if f0 * f1 < 0.0 {
            let (mut lo, mut hi, mut flo) = (w0, w1, f0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let fm = f(mid);
                if fm * flo > 0.0 {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-14 * hi {
                    break;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        (w0, f0) = (w1, f1);
    }
    Ok(out)
}

/// One section's wave properties, for `convert`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionWaves {
    /// `pipe`, `collars`, …
    pub name: String,
    /// Length (m).
    pub length_m: f64,
    /// c_t = √(G/ρ) (m/s).
    pub torsional_wave_speed_m_per_s: f64,
    /// c_a = √(E/ρ) (m/s).
    pub axial_wave_speed_m_per_s: f64,
    /// L/c_t (s).
    pub torsional_travel_time_s: f64,
    /// L/c_a (s).
    pub axial_travel_time_s: f64,
    /// ζ_t = J√(Gρ) (N·m·s/rad).
    pub torsional_impedance_n_m_s: f64,
    /// Z_a = A√(Eρ) (N·s/m).
    pub axial_impedance_n_s_per_m: f64,
}

/// The wave properties of a string and its first natural frequencies (Hz), free bit end.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StringWaves {
    /// Per section, top to bottom.
    pub sections: Vec<SectionWaves>,
    /// Torsional, fixed top (Hz).
    pub torsional_fixed_top_hz: Vec<f64>,
    /// Torsional, free top (Hz; the rigid-body mode at 0 not listed).
    pub torsional_free_top_hz: Vec<f64>,
    /// Axial, fixed top (Hz).
    pub axial_fixed_top_hz: Vec<f64>,
    /// Axial, free top (Hz).
    pub axial_free_top_hz: Vec<f64>,
}

/// [`StringWaves`] of named sections, with `count` frequencies of each kind.
pub fn string_waves(named: &[(&str, WaveSection)], count: usize) -> Result<StringWaves> {
    let sections: Vec<WaveSection> = named.iter().map(|(_, s)| *s).collect();
    let hz = |wave, top| -> Result<Vec<f64>> {
        Ok(natural_frequencies(&sections, wave, top, 0.0, count)?
            .into_iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect())
    };
    Ok(StringWaves {
        sections: named
            .iter()
            .map(|(n, s)| SectionWaves {
                name: (*n).to_string(),
                length_m: s.length_m,
                torsional_wave_speed_m_per_s: s.wave_speed(Wave::Torsional),
                axial_wave_speed_m_per_s: s.wave_speed(Wave::Axial),
                torsional_travel_time_s: s.travel_time(Wave::Torsional),
                axial_travel_time_s: s.travel_time(Wave::Axial),
                torsional_impedance_n_m_s: s.impedance(Wave::Torsional),
                axial_impedance_n_s_per_m: s.impedance(Wave::Axial),
            })
            .collect(),
        torsional_fixed_top_hz: hz(Wave::Torsional, NaturalTop::Fixed)?,
        torsional_free_top_hz: hz(Wave::Torsional, NaturalTop::Free)?,
        axial_fixed_top_hz: hz(Wave::Axial, NaturalTop::Fixed)?,
        axial_free_top_hz: hz(Wave::Axial, NaturalTop::Free)?,
    })
}

/// [`string_waves`] of a rig's pipe and collars.
pub fn rig_waves(rig: &crate::params::rig::RigDescription, count: usize) -> Result<StringWaves> {
    rig.validate()?;
    string_waves(
        &[
            ("pipe", WaveSection::tube(&rig.pipe, &rig.material)),
            ("collars", WaveSection::tube(&rig.collars, &rig.material)),
        ],
        count,
    )
}

/// The rig parameters `critical --config --vary NAME` varies for the distributed model.
pub const VARY: [&str; 5] = [
    "rpm",
    "wob",
    "top_reflection",
    "torsional_damping_per_s",
    "axial_damping_per_s",
];

/// The rig with the parameter `name` (one of [`VARY`]) set to `v`, validated; a weight on bit
/// replaces a rate of penetration.
pub fn varied(
    rig: &crate::params::rig::RigDescription,
    name: &str,
    v: f64,
) -> Result<crate::params::rig::RigDescription> {
    let mut r = *rig;
    let mut d = r.distributed.unwrap_or_default();
    let op = r.operating.as_mut();
    match (name, op) {
        ("rpm", Some(op)) => op.rpm = v,
        ("wob", Some(op)) => {
            op.weight_on_bit_n = Some(v);
            op.rate_of_penetration_m_per_h = None;
        }
        ("top_reflection", _) => d.top_reflection = v,
        ("torsional_damping_per_s", _) => d.torsional_damping_per_s = v,
        ("axial_damping_per_s", _) => d.axial_damping_per_s = v,
        _ => {
            return Err(Error::InvalidSystem(
                "no operating point: give [operating] rpm and weight_on_bit_n or rate_of_penetration_m_per_h".into(),
            ));
        }
    }
    r.distributed = Some(d);
    r.validate()?;
    Ok(r)
}
