//! `chart` with a top drive (issue 12, lumped, dimensionless): the boundary of a heavy stiff top
//! against today's rigid D-subdivision, and a soft top's boundary points as roots on the axis.

use drillstab::Parameter;
use drillstab::boundary::line::{CrossingConfig, crossings_along};
use drillstab::chart::{Axis, CellState};
use drillstab::params::DimensionlessParams;
use drillstab::top_drive::chart::top_drive_chart;
use drillstab::top_drive::linear::{ControllerGroups, TopBoundary, TopDriveCharacteristic};
use num_complex::Complex64;

/// The torsional test point (κ = 1; ERRATA §4's closed-form boundary for a rigid top).
fn base() -> DimensionlessParams {
    DimensionlessParams {
        n_blades: 4,
        nu: 0.1,
        kappa: 1.0,
        c_axial: 0.05,
        c_torsional: 0.05,
        psi: 0.1,
        omega: 1.0,
    }
}

fn axes() -> (Axis, Axis) {
    (
        Axis {
            parameter: Parameter::Omega,
            lo: 0.6,
            hi: 2.6,
            cells: 4,
        },
        Axis {
            parameter: Parameter::Psi,
            lo: 0.02,
            hi: 0.62,
            cells: 24,
        },
    )
}

/// n = G(λ² + 1.4λ + 1): a top drive G times heavier and stiffer (j, g_p, g_i ∝ G).
fn stiff(g: f64) -> TopBoundary {
    TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: g,
        kp: 1.4 * g,
        ki: g,
        z_torque: None,
        torque_limit: None,
    })
}

#[test]
fn a_very_stiff_top_drive_draws_the_rigid_boundary() {
    let (x, y) = axes();
    let budget = drillstab::Budget::unlimited();
    let chart = top_drive_chart(&base(), &stiff(1e10), &x, &y, &budget).unwrap();
    assert_eq!(chart.disagreements, 0);
    let mut compared = 0;
    for i in 0..x.cells {
        let omega = x.centre(i);
        // today's rigid path: every crossing of the line in Ψ (D-subdivision on D's closed form)
        let p = Parameter::Omega.with(&base(), omega);
        let rigid = crossings_along(
            &p,
            Parameter::Psi,
            y.centre(0),
            y.centre(y.cells - 1),
            &CrossingConfig::default(),
        )
        .unwrap();
        let mine: Vec<_> = chart
            .curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|pt| pt.x == omega)
            .collect();
        assert_eq!(
            mine.len(),
            rigid.transitions.len(),
            "Ω = {omega}: {mine:?} vs {rigid:?}"
        );
        for (a, b) in mine.iter().zip(&rigid.transitions) {
            assert!(
                (a.y / b.value - 1.0).abs() <= 1e-8,
                "Ω = {omega}: Ψ {} vs rigid {}",
                a.y,
                b.value
            );
            assert!((a.frequency / b.frequency - 1.0).abs() <= 1e-6);
            compared += 1;
        }
    }
    assert!(compared >= x.cells, "{compared}");
    // and the cells: stable below the first crossing, as the rigid chart
    assert_eq!(chart.states[0], CellState::Stable);
}

#[test]
fn a_soft_top_drive_boundary_point_is_a_root_on_the_axis() {
    // the RGD rig's soft torque in groups: j = 25, g_p = 4z = 3.72, g_i = j (f_c at ω_T)
    let soft = TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: 25.0,
        kp: 3.72,
        ki: 25.0,
        z_torque: None,
        torque_limit: None,
    });
    let (x, y) = axes();
    let chart = top_drive_chart(&base(), &soft, &x, &y, &drillstab::Budget::unlimited()).unwrap();
    assert_eq!(chart.disagreements, 0);
    let points: Vec<_> = chart.curves.iter().flat_map(|c| c.points.iter()).collect();
    assert!(!points.is_empty());
    for pt in points {
        let p = Parameter::Psi.with(&Parameter::Omega.with(&base(), pt.x), pt.y);
        let cf = TopDriveCharacteristic::new(&p, &soft).unwrap();
        let lambda = Complex64::new(0.0, pt.frequency);
        let (d, scale) = cf.value_at_psi(lambda, pt.y);
        assert!(
            d.norm() <= 1e-8 * scale,
            "{pt:?}: |D(iω)| = {:e} of {scale:e}",
            d.norm()
        );
        // second method: D is affine in Ψ, so Ψ(iω) = [a₀ + (1−κ)E]T/(E a₀ Q) is real there
        let psi = cf.psi_on_axis(pt.frequency);
        assert!(
            (psi.re / pt.y - 1.0).abs() <= 1e-7 && psi.im.abs() <= 1e-7 * pt.y,
            "{pt:?}: Ψ(iω) = {psi}"
        );
    }
    // it moves the boundary off the rigid one
    let rigid = crossings_along(
        &Parameter::Omega.with(&base(), x.centre(0)),
        Parameter::Psi,
        y.centre(0),
        y.centre(y.cells - 1),
        &CrossingConfig::default(),
    )
    .unwrap();
    let first = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter())
        .filter(|p| p.x == x.centre(0))
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    println!(
        "Ω = {}: rigid onset {:?}, soft {first}",
        x.centre(0),
        rigid.first_instability
    );
    assert!((first - rigid.first_instability.unwrap()).abs() > 1e-3);
}

#[test]
fn a_rigid_top_and_bad_groups_are_refused_with_names() {
    let (x, y) = axes();
    let b = drillstab::Budget::unlimited();
    let e = top_drive_chart(&base(), &TopBoundary::Rigid, &x, &y, &b).unwrap_err();
    assert!(e.to_string().contains("compute_chart"), "{e}");
    let bad = TopBoundary::Controlled(ControllerGroups {
        inertia_ratio: -1.0,
        kp: 1.0,
        ki: 1.0,
        z_torque: None,
        torque_limit: None,
    });
    let e = top_drive_chart(&base(), &bad, &x, &y, &b).unwrap_err();
    assert!(
        e.to_string().starts_with("top-drive inertia ratio must be"),
        "{e}"
    );
}
