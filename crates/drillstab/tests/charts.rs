//! Charts: the paper's figures (grid and curves agree everywhere), the closed forms of
//! ERRATA §4–§5 on the traced curves, and the count stepping by two across curves.

use drillstab::DimensionlessParams;
use drillstab::characteristic::DrillStringCharacteristic;
use drillstab::chart::figures::{FigureSpec, paper_figures};
use drillstab::chart::{ChartConfig, StabilityChart, compute_chart};
use drillstab::spectrum::count_roots_right_of;
use std::f64::consts::PI;

fn charts(spec: &FigureSpec) -> Vec<StabilityChart> {
    let config = ChartConfig::default();
    match &spec.family {
        None => vec![compute_chart(&spec.base, spec.x, spec.y, &config).unwrap()],
        Some((p, values)) => values
            .iter()
            .map(|&v| compute_chart(&p.with(&spec.base, v), spec.x, spec.y, &config).unwrap())
            .collect(),
    }
}

fn figure(id: &str) -> FigureSpec {
    paper_figures().into_iter().find(|f| f.id == id).unwrap()
}

#[test]
fn every_paper_figure_has_zero_grid_curve_disagreements() {
    for spec in paper_figures() {
        for c in charts(&spec) {
            assert_eq!(c.disagreements, 0, "figure {} ({:?})", spec.id, c.base);
            assert!(!c.curves.is_empty(), "figure {}", spec.id);
        }
    }
}

#[test]
fn torsional_chart_lobes_touch_the_minimum_and_follow_the_closed_form() {
    for id in ["6a", "6b"] {
        let spec = figure(id);
        let ct = spec.base.c_torsional;
        let psi_min = 2.0 * ct * (1.0 - ct);
        let c = &charts(&spec)[0];
        let mut lobes_seen = 0;
        for curve in &c.curves {
            // every point is on Ψ(ω) = [(1−ω²)² + 4c_T²ω²] / (2(1−ω²)) (ERRATA §4)
            for p in &curve.points {
                let w = p.frequency;
                let psi = ((1.0 - w * w).powi(2) + 4.0 * ct * ct * w * w) / (2.0 * (1.0 - w * w));
                assert!(
                    (p.y - psi).abs() <= 1e-9 * psi.max(1.0),
                    "{id}: {p:?} vs {psi}"
                );
                assert!(p.y >= psi_min * (1.0 - 1e-12));
            }
            // a lobe whose tip lies inside the chart touches the minimum (to the step size)
            let lowest = curve
                .points
                .iter()
                .map(|p| p.y)
                .fold(f64::INFINITY, f64::min);
            let tip_inside = curve
                .points
                .iter()
                .any(|p| (p.frequency - (1.0 - 2.0 * ct).sqrt()).abs() < 0.02);
            if tip_inside {
                lobes_seen += 1;
                assert!(
                    lowest <= psi_min * 1.01,
                    "{id}: lobe minimum {lowest} vs {psi_min}"
                );
            }
            // for large Ω the boundary lies above the asymptote (28) Ψ = NΩc_T/π
            for p in curve.points.iter().filter(|p| p.x > 3.0) {
                assert!(p.y > 4.0 * p.x * ct / PI, "{id}: {p:?} below the asymptote");
            }
        }
        assert!(lobes_seen >= 2, "{id}: {lobes_seen} lobes");
    }
}

#[test]
fn axial_chart_tips_at_kappa_max_and_region_ends_at_omega_max() {
    for id in ["5a", "5b"] {
        let spec = figure(id);
        let ca = spec.base.c_axial;
        let kappa_max = 1.0 - 2.0 * ca * (1.0 - ca * ca).sqrt();
        // ν = 1 in these charts, so Ω reads as νΩ
        let omega_max = 1.0 / 4.0 * 2.0 * PI * (2.0 - 4.0 * ca * ca).sqrt()
            / (2.0 * PI - (4.0 * ca * ca - 1.0).acos());
        let c = &charts(&spec)[0];
        let points: Vec<_> = c.curves.iter().flat_map(|cu| cu.points.iter()).collect();
        let top = points.iter().map(|p| p.y).fold(0.0, f64::max);
        assert!(
            top <= kappa_max + 1e-9 && top >= kappa_max - 1e-3,
            "{id}: highest κ {top} vs {kappa_max}"
        );
        let right = points.iter().map(|p| p.x).fold(0.0, f64::max);
        assert!(
            (right / omega_max - 1.0).abs() < 1e-6,
            "{id}: rightmost νΩ {right} vs {omega_max}"
        );
        // and the grid: no unstable cell right of Ω_max or above κ_max
        for j in 0..c.y.cells {
            for i in 0..c.x.cells {
                if c.x.centre(i) > omega_max || c.y.centre(j) > kappa_max {
                    assert_eq!(c.counts[j * c.x.cells + i], Some(0));
                }
            }
        }
    }
}

#[test]
fn fast_axial_limit_of_the_torsional_boundary() {
    // ERRATA §5: κ = 0, ν ≪ 1: Ψ_c → c_T/(νc_A). The first torsional instability along Ψ
    // at Ω = 5 converges to it at first order in ν: halving ν halves the relative deviation.
    use drillstab::Parameter;
    use drillstab::boundary::{CrossingConfig, ModeFilter, crossings_along};
    let config = CrossingConfig {
        mode: ModeFilter::Torsional,
        ..CrossingConfig::default()
    };
    for ca in [0.05, 0.25] {
        let mut deviations = Vec::new();
        for nu in [0.04, 0.02, 0.01, 0.005] {
            let predicted = 0.05 / (nu * ca);
            let p = DimensionlessParams {
                n_blades: 4,
                nu,
                kappa: 0.0,
                c_axial: ca,
                c_torsional: 0.05,
                psi: 0.0,
                omega: 5.0,
            };
            let r = crossings_along(&p, Parameter::Psi, 0.0, 3.0 * predicted, &config).unwrap();
            let first = r
                .first_instability
                .unwrap_or_else(|| panic!("c_A {ca}, ν {nu}: {r:?}"));
            deviations.push(first / predicted - 1.0);
        }
        // the ratios of successive deviations approach 1/2 (first order), pre-asymptotic first
        let orders: Vec<f64> = deviations.windows(2).map(|w| w[1] / w[0]).collect();
        assert!(
            (orders[2] - 0.5).abs() < 0.03,
            "c_A = {ca}: deviations {deviations:?}"
        );
        assert!(
            (orders[1] - 0.5).abs() < 0.06,
            "c_A = {ca}: deviations {deviations:?}"
        );
        assert!(deviations[3].abs() < 0.01, "c_A = {ca}: {deviations:?}");
    }
}

fn count(p: &DimensionlessParams) -> usize {
    count_roots_right_of(&DrillStringCharacteristic::new(p).unwrap(), 0.0)
        .unwrap()
        .count
}

#[test]
fn count_steps_by_two_across_traced_curves() {
    // At points along every curve, step 1e-4 (relative to the axis range) along the normal,
    // to either side: the count differs by two, higher on the side the curve marks unstable.
    // Points within ten steps of another curve are left out (two curves cross there).
    let base = DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 0.5,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 0.0,
        omega: 1.0,
    };
    let x = drillstab::chart::Axis {
        parameter: drillstab::Parameter::Omega,
        lo: 0.3,
        hi: 8.0,
        cells: 60,
    };
    let y = drillstab::chart::Axis {
        parameter: drillstab::Parameter::Psi,
        lo: 0.0,
        hi: 6.0,
        cells: 40,
    };
    let c = compute_chart(&base, x, y, &ChartConfig::default()).unwrap();
    assert_eq!(c.disagreements, 0);
    let h = 1e-4;
    let all: Vec<(usize, f64, f64)> = c
        .curves
        .iter()
        .enumerate()
        .flat_map(|(k, cu)| {
            cu.points
                .iter()
                .map(move |p| (k, x.coordinate(p.x), y.coordinate(p.y)))
        })
        .collect();
    let (mut checked, mut crowded) = (0, 0);
    for (k, curve) in c.curves.iter().enumerate() {
        for p in curve.points.iter().step_by(2) {
            let (px, py) = (x.coordinate(p.x), y.coordinate(p.y));
            if !(0.01..0.99).contains(&px) || !(0.01..0.99).contains(&py) {
                continue;
            }
            if all.iter().any(|&(o, ox, oy)| {
                o != k && ((ox - px).powi(2) + (oy - py).powi(2)).sqrt() < 10.0 * h
            }) {
                crowded += 1;
                continue;
            }
            // normal in normalised coordinates, oriented to the unstable side
            let (gx, gy) = (
                p.unstable_side.0 * (x.hi - x.lo),
                p.unstable_side.1 * (y.hi - y.lo),
            );
            let n = (gx * gx + gy * gy).sqrt();
            let (nx, ny) = (gx / n, gy / n);
            let at = |s: f64| {
                let q = x.parameter.with(&base, x.value(px + s * nx));
                y.parameter.with(&q, y.value(py + s * ny))
            };
            let (stable_side, unstable_side) = (count(&at(-h)), count(&at(h)));
            assert_eq!(unstable_side, stable_side + 2, "curve {k} at {p:?}");
            checked += 1;
        }
    }
    assert!(
        checked > 50 && crowded * 10 < checked,
        "checked {checked}, crowded {crowded}"
    );
}

#[test]
fn three_methods_agree_on_every_cell() {
    // cell count (argument principle), count implied by the column crossings, and the sign of
    // the spectral abscissa (collocation + Newton), on the coupled Ω–Ψ chart
    let base = DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 0.5,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 0.0,
        omega: 1.0,
    };
    let x = drillstab::chart::Axis {
        parameter: drillstab::Parameter::Omega,
        lo: 0.2,
        hi: 20.0,
        cells: 40,
    };
    let y = drillstab::chart::Axis {
        parameter: drillstab::Parameter::Psi,
        lo: 0.0,
        hi: 15.0,
        cells: 30,
    };
    let config = ChartConfig {
        abscissa: true,
        ..ChartConfig::default()
    };
    let c = compute_chart(&base, x, y, &config).unwrap();
    assert_eq!(c.disagreements, 0);
    assert_eq!(c.abscissa_disagreements, 0);
    assert!(c.abscissa.as_ref().unwrap().iter().all(|a| a.is_some()));
}
