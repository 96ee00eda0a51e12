//! Named quasi-polynomial families.
//!
//! **`torsional_wave`**: the torsional drill string as a wave equation (issue 11, part 3;
//! `deep_strings.md`), time in units of the one-way travel time L/c_t:
//!
//! ```text
//! D(s) = s·(1 + η e^{−2s}) − K·(1 − η e^{−2s})·(1 − e^{−s t_N}),
//! t_N = 1/Ω̄₀,  Ω̄₀ = ω₀NL/(2πc_t),  K = Ω̄₀·T_c0/(ζ_t ω₀)
//! ```
//!
//! η the top's reflection coefficient (1 rigid, 0 matched), t_N the blade-pass delay, K the
//! cutting gain. Expanded into terms:
//! s − K; (Kη + ηs)e^{−2s}; K e^{−s t_N}; −Kη e^{−s(2 + t_N)}. s = 0 is a root for every K
//! and is deflated. Closed forms: the essential abscissa c_D = ln(η)/2 (one neutral delay);
//! with a matched top (η = 0) the equation is s = K(1 − e^{−s t_N}) and K_crit·t_N = 1
//! ([`matched_top_critical_gain`]); at high speed (t_N → 0 at fixed K t_N = a) it tends to
//! s[(1 − a) + η(1 + a)e^{−2s}] = 0, stable while a < (1 − η)/(1 + η)
//! ([`high_speed_critical_product`]).

use super::template::{Expr, QuasiTemplate, TermTemplate};
use super::{QuasiPolynomial, Term};
use crate::error::{Error, Result};

/// Names of the presets, for messages.
pub const PRESETS: [&str; 1] = ["torsional_wave"];

fn check(eta: f64, k: f64, omega_bar: f64) -> Result<()> {
    if !(-1.0..=1.0).contains(&eta) {
        return Err(Error::invalid("eta", eta, "in [-1, 1]"));
    }
    if !k.is_finite() {
        return Err(Error::invalid("K", k, "finite"));
    }
    if !(omega_bar.is_finite() && omega_bar > 0.0) {
        return Err(Error::invalid("omega_bar", omega_bar, "> 0"));
    }
    Ok(())
}

/// The torsional wave model's D(s) at (η, K, Ω̄₀), s = 0 deflated.
pub fn torsional_wave(eta: f64, k: f64, omega_bar: f64) -> Result<QuasiPolynomial> {
    check(eta, k, omega_bar)?;
    let t = 1.0 / omega_bar;
    QuasiPolynomial::new(
        &[
            Term {
                poly: vec![-k, 1.0],
                delay: 0.0,
            },
            Term {
                poly: vec![k * eta, eta],
                delay: 2.0,
            },
            Term {
                poly: vec![k],
                delay: t,
            },
            Term {
                poly: vec![-k * eta],
                delay: 2.0 + t,
            },
        ],
        true,
    )
}

/// The same family as a template with parameters `eta`, `K`, `omega_bar`.
pub fn torsional_wave_template(eta: f64, k: f64, omega_bar: f64) -> Result<QuasiTemplate> {
    check(eta, k, omega_bar)?;
    let e = |s: &str| Expr::parse(s, "torsional_wave").expect("preset expressions parse");
    QuasiTemplate::new(
        vec![
            TermTemplate {
                poly: vec![e("-K"), e("1")],
                delay: e("0"),
            },
            TermTemplate {
                poly: vec![e("K*eta"), e("eta")],
                delay: e("2"),
            },
            TermTemplate {
                poly: vec![e("K")],
                delay: e("1/omega_bar"),
            },
            TermTemplate {
                poly: vec![e("-K*eta")],
                delay: e("2 + 1/omega_bar"),
            },
        ],
        vec![
            ("eta".into(), eta),
            ("K".into(), k),
            ("omega_bar".into(), omega_bar),
        ],
        true,
    )
}

/// A preset by name, at the given parameter values (missing ones: η = 0.7, K = 0.1,
/// Ω̄₀ = 1).
pub fn preset_template(name: &str, values: &[(String, f64)]) -> Result<QuasiTemplate> {
    match name {
        "torsional_wave" => {
            let mut t = torsional_wave_template(0.7, 0.1, 1.0)?;
            for (n, v) in values {
                t = t.with(n, *v)?;
            }
            Ok(t)
        }
        other => Err(Error::InvalidQuasiPolynomial(format!(
            "unknown preset `{other}` (known: {})",
            PRESETS.join(", ")
        ))),
    }
}

/// K_crit = 1/t_N = Ω̄₀ for a matched top (η = 0): the real root crosses at s = 0.
pub fn matched_top_critical_gain(omega_bar: f64) -> f64 {
    omega_bar
}

/// lim K_crit·t_N as Ω̄₀ → ∞: (1 − η)/(1 + η).
pub fn high_speed_critical_product(eta: f64) -> f64 {
    (1.0 - eta) / (1.0 + eta)
}
