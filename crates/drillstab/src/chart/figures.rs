//! The paper's Figures 5–9, with the corrections of ERRATA §3–§5, as chart specifications.

use super::Axis;
use crate::params::{DimensionlessParams, Parameter};

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Whole-system verdict (shaded) with every boundary curve.
    WholeSystem,
    /// Torsional-mode boundaries only, one curve family per member.
    TorsionalFamily,
}

/// One figure: fixed parameters, axes, an optional family, and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSpec {
    /// `5a`, `5b`, `6a`, `6b`, `7`, `8`, `9`.
    pub id: &'static str,
    /// Title (what is plotted).
    pub title: String,
    /// Fixed parameters.
    pub base: DimensionlessParams,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Label of the horizontal axis, when it is not the parameter itself.
    pub x_label: Option<String>,
    /// The varied family (parameter and values), for family views.
    pub family: Option<(Parameter, Vec<f64>)>,
    /// What is plotted.
    pub view: View,
    /// Caption lines: what is plotted and what the paper got wrong.
    pub caption: Vec<String>,
}

fn params(nu: f64, kappa: f64, ca: f64, ct: f64) -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu,
        kappa,
        c_axial: ca,
        c_torsional: ct,
        psi: 0.0,
        omega: 1.0,
    }
}

/// All seven figures.
pub fn paper_figures() -> Vec<FigureSpec> {
    let mut out = Vec::new();
    for (id, ca) in [("5a", 0.05), ("5b", 0.25)] {
        out.push(FigureSpec {
            id,
            title: format!("Fig. {id}: axial stability (Ψ = 0), N = 4, c_A = {ca}"),
            base: params(1.0, 0.5, ca, 0.05),
            x: Axis { parameter: Parameter::Omega, lo: 0.02, hi: 1.0, cells: 200 },
            y: Axis { parameter: Parameter::Kappa, lo: 0.0, hi: 1.0, cells: 150 },
            x_label: Some("νΩ (computed with ν = 1: at Ψ = 0 the chart depends on νΩ only)".into()),
            family: None,
            view: View::WholeSystem,
            caption: vec![
                "Whole system at Ψ = 0 = the axial mode (torsional roots are damped). Unstable below the lobes.".into(),
                "Closed forms (ERRATA §4): tips at κ_max = 1 − 2c_A√(1 − c_A²), region ends at νΩ_max of eq. (27).".into(),
                "Paper: eq. (25) is wrong as printed (ERRATA §2); lobe k counts U = ωΔτ/2π in [k−1, k).".into(),
            ],
        });
    }
    for (id, ct) in [("6a", 0.1), ("6b", 0.25)] {
        out.push(FigureSpec {
            id,
            title: format!("Fig. {id}: torsional stability (κ = 1), N = 4, c_T = {ct}"),
            base: params(0.1, 1.0, 0.05, ct),
            x: Axis { parameter: Parameter::Omega, lo: 0.1, hi: 10.0, cells: 200 },
            y: Axis { parameter: Parameter::Psi, lo: 0.0, hi: 3.0, cells: 150 },
            x_label: None,
            family: None,
            view: View::WholeSystem,
            caption: vec![
                "Whole system at κ = 1 = the torsional mode (the axial factor is a damped oscillator). Unstable above the lobes.".into(),
                format!(
                    "Every lobe touches Ψ = 2c_T(1 − c_T) = {:.4}; for large Ω the boundary approaches eq. (28), Ψ = NΩc_T/π, from above.",
                    2.0 * ct * (1.0 - ct)
                ),
                "Paper: Ψ and ψ are mixed in eq. (25), eq. (17) has the wrong units (ERRATA §3).".into(),
            ],
        });
    }
    out.push(FigureSpec {
        id: "7",
        title: "Fig. 7: torsional-mode boundaries, family of κ (N = 4, ν = 0.1, c_A = c_T = 0.05)".into(),
        base: params(0.1, 0.0, 0.05, 0.05),
        x: Axis { parameter: Parameter::Omega, lo: 0.1, hi: 10.0, cells: 160 },
        y: Axis { parameter: Parameter::Psi, lo: 0.0, hi: 15.0, cells: 120 },
        x_label: None,
        family: Some((Parameter::Kappa, vec![0.0, 0.01, 0.1, 0.5, 1.0])),
        view: View::TorsionalFamily,
        caption: vec![
            "Torsional-type roots only: at these κ the axial mode is already unstable at Ψ = 0 for most Ω (ERRATA §5),".into(),
            "so the paper's Figs. 7–9 cannot be whole-system charts. Smaller κ stabilises the torsional mode.".into(),
        ],
    });
    out.push(FigureSpec {
        id: "8",
        title: "Fig. 8 (caption's parameters): torsional-mode boundaries, family of ν (N = 4, κ = 0, c_A = c_T = 0.05)".into(),
        base: params(0.1, 0.0, 0.05, 0.05),
        x: Axis { parameter: Parameter::Omega, lo: 0.1, hi: 10.0, cells: 160 },
        y: Axis { parameter: Parameter::Psi, lo: 0.0, hi: 50.0, cells: 120 },
        x_label: None,
        family: Some((Parameter::Nu, vec![0.025, 0.05, 0.1, 0.2])),
        view: View::TorsionalFamily,
        caption: vec![
            "The paper's text gives Fig. 8 to c_A, its caption (whose fixed list we follow) to ν; both call it 'axial stiffness' (ERRATA §3).".into(),
            "Fast-axial limit: Ψ_c ≈ c_T/(νc_A), nearly independent of Ω (ERRATA §5). Smaller ν stabilises.".into(),
        ],
    });
    out.push(FigureSpec {
        id: "9",
        title: "Fig. 9 (caption's parameters): torsional-mode boundaries, family of c_A (N = 4, κ = 0, ν = 0.01, c_T = 0.05)".into(),
        base: params(0.01, 0.0, 0.05, 0.05),
        x: Axis { parameter: Parameter::Omega, lo: 0.1, hi: 10.0, cells: 160 },
        y: Axis { parameter: Parameter::Psi, lo: 0.0, hi: 250.0, cells: 120 },
        x_label: None,
        family: Some((Parameter::CAxial, vec![0.025, 0.05, 0.1, 0.25])),
        view: View::TorsionalFamily,
        caption: vec![
            "The paper's text gives Fig. 9 to ν, its caption (followed here) to c_A (ERRATA §3).".into(),
            "Larger c_A lowers Ψ_c ≈ c_T/(νc_A): it destabilises the torsional mode, contrary to §3.3 (ERRATA §5).".into(),
        ],
    });
    out
}
