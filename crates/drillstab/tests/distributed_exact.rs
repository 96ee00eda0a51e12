//! scratch
use drillstab::budget::Budget;
use drillstab::distributed::DampingForm;
use drillstab::distributed::exact::ExactLoop;
use drillstab::distributed::linear::DistributedModel;
use drillstab::params::rig::{RigDescription, parse_rig_toml};
use drillstab::quasi::roots::QuasiConfig;
use num_complex::Complex64;
mod common;
use common::newton_on;

fn well_a() -> RigDescription {
    let text = include_str!("../../../examples/well_a_distributed.toml");
    parse_rig_toml(text).unwrap().unwrap()
}
fn torsion_only(wob: f64) -> DistributedModel {
    let mut rig = well_a();
    let mut d = rig.distributed.unwrap();
    d.axial = false;
    rig.distributed = Some(d);
    let mut op = rig.operating.unwrap();
    op.weight_on_bit_n = Some(wob);
    DistributedModel::from_rig(&rig, Some(op)).unwrap()
}

#[test]
fn scratch() {
    let m = torsion_only(40e3);
    let t_u = 1.0 / well_a().torsional_frequency().unwrap();
    println!("t_u {t_u}");
    let ex = ExactLoop::new(&m, t_u, None).unwrap();
    let qp = ex.quasi_polynomial();
    for l in [
        Complex64::new(0.1, 0.3),
        Complex64::new(-0.05, 3.0),
        Complex64::new(0.0, 30.0),
    ] {
        let h = qp.eval_reduced(l);
        let (v, d) = ex.reduced(l, DampingForm::HighFrequency);
        let (ve, de) = ex.reduced(l, DampingForm::Exact);
        println!(
            "{l}: hf {} vs {} ; d {} vs {}; exact {ve} {de}",
            h.value, v, h.derivative, d
        );
        let hh = 1e-6;
        let fd = (ex.reduced(l + hh, DampingForm::Exact).0
            - ex.reduced(l - hh, DampingForm::Exact).0)
            / (2.0 * hh);
        println!("   fd {fd}");
    }
    let t0 = std::time::Instant::now();
    let c = ex.count_right_of(0.0, &Budget::unlimited()).unwrap();
    println!("exact count {c:?} in {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let c = drillstab::quasi::count::count_right_of(qp, 0.0, &Budget::unlimited()).unwrap();
    println!("hf count {c:?} in {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let s = ex.spectrum(&QuasiConfig::default()).unwrap();
    println!("spectrum in {:?}", t0.elapsed());
    println!(
        "exact {:?} {:?} complete {} floor {} notes {:?}",
        s.exact.verdict, s.exact.unstable_count, s.exact.complete, s.exact.floor, s.exact.notes
    );
    for (r, c) in s.high_frequency.roots.iter().zip(&s.continued) {
        let second = c.map(|c| newton_on(&m, DampingForm::Exact, c / t_u) * t_u);
        println!("hf {} -> {:?}  second {:?}", r.lambda(), c, second);
    }
    for r in &s.exact.roots {
        println!("exact root {} res {:.1e}", r.lambda(), r.residual);
    }
}
