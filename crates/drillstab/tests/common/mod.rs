//! Helpers shared by the distributed-string tests.

use drillstab::distributed::DampingForm;
use drillstab::distributed::linear::DistributedModel;
use num_complex::Complex64;

/// Newton on D(s) of `form` (complex transfer matrices, central-difference derivative)
/// from `start` (1/s): a second method beside the library's `exact_root`.
pub fn newton_on(model: &DistributedModel, form: DampingForm, start: Complex64) -> Complex64 {
    let mut s = start;
    for _ in 0..100 {
        let h = 1e-6 * s.norm().max(1e-3);
        let v = model.characteristic(s, form);
        let dv =
            (model.characteristic(s + h, form) - model.characteristic(s - h, form)) / (2.0 * h);
        let step = v / dv;
        s -= step;
        if step.norm() <= 1e-11 * s.norm().max(1e-3) {
            return s;
        }
    }
    panic!("Newton from {start} did not converge (at {s})");
}
