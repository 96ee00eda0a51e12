//! Rightmost roots against DDE-BIFTOOL (shared/reference/reference_roots.csv, copied to
//! tests/data: solution-operator discretisation with Newton correction, confirmed by an
//! independent pseudospectral computation to 1e-13).

use drillstab::DimensionlessParams;
use drillstab::spectrum::{SpectrumConfig, Verdict, drill_string_spectrum};

struct Point {
    params: DimensionlessParams,
    roots: Vec<(f64, f64)>,
}

fn reference_points() -> Vec<Point> {
    let text = include_str!("data/reference_roots.csv");
    let mut points: Vec<Point> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let params = DimensionlessParams {
            n_blades: f[0] as u32,
            nu: f[1],
            kappa: f[2],
            c_axial: f[3],
            c_torsional: f[4],
            psi: f[5],
            omega: f[6],
        };
        match points.last_mut() {
            Some(p) if p.params == params => p.roots.push((f[8], f[9])),
            _ => points.push(Point {
                params,
                roots: vec![(f[8], f[9])],
            }),
        }
    }
    points
}

fn close(a: (f64, f64), b: (f64, f64)) -> bool {
    let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    let scale = (b.0 * b.0 + b.1 * b.1).sqrt().max(1.0);
    d <= 1e-10 * scale
}

#[test]
fn rightmost_roots_match_dde_biftool_to_1e_10() {
    let points = reference_points();
    assert_eq!(points.len(), 24);
    for p in &points {
        let lowest = p.roots.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
        let config = SpectrumConfig {
            min_real_part: Some(lowest - 1e-3),
            ..SpectrumConfig::default()
        };
        let s = drill_string_spectrum(&p.params, &config).unwrap();
        assert!(s.complete, "{:?}: {:?}", p.params, s.notes);
        // The reference lists the rightmost roots in order; ours must start the same way.
        for (k, r) in p.roots.iter().enumerate() {
            let ours = (s.roots[k].re, s.roots[k].im);
            let matched = close(ours, *r)
                || (r.1 != 0.0
                    && close((ours.0, -ours.1), *r)
                    && close((s.roots[k ^ 1].re, s.roots[k ^ 1].im), *r));
            assert!(
                matched,
                "{:?} rank {}: ours {:?}, reference {:?}",
                p.params,
                k + 1,
                ours,
                r
            );
        }
        let unstable = p.roots[0].0 > 0.0;
        let expected = if unstable {
            Verdict::Unstable
        } else {
            Verdict::Stable
        };
        assert_eq!(s.verdict, expected, "{:?}", p.params);
    }
}
