//! Dormand–Prince 5(4) step (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! Table 5.2) on a fixed-size state, with the error estimate of the embedded 4th-order pair.

/// State size of the drill-string model: [u, u′, φ, φ′, φ_t, φ_t′, w] (the last three: the top
/// drive's angle and speed deviation, which with a PI is also minus its speed-error integral,
/// and Z-torque's low-passed pipe torque; they stay exactly 0 under a rigid top).
pub const DIM: usize = 7;
/// A state.
pub type State = [f64; DIM];

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const B_STAR: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Coefficients d of the 4th-order continuous extension of Dormand–Prince 5(4) (Hairer,
/// Nørsett & Wanner, *Solving ODEs I*, §II.6, the dense output of DOPRI5; d₂ = 0).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// How many leading components of the state a step moves ([`dp5_step`], [`dense`]): the
/// string's four [u, u′, φ, φ′], or all seven with a top drive. Under a rigid top the top
/// drive's three states have derivative 0 by construction (`Model::derivatives`) and stay
/// exactly 0, so stepping them changes no bit; it cost three of the seven lanes of every
/// stage sum and of every reading of the continuous extension (6 % of a run at the typical
/// point).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Width {
    /// [u, u′, φ, φ′]; the rest is carried unchanged.
    String,
    /// All [`DIM`] components.
    WithTop,
}

/// One step from (t, y) with derivative `f0` = f(t, y): returns (y_new, f(t+h, y_new), error
/// estimate, dense coefficient r = hΣdₖkₖ of [`dense`]), or `None` if the right-hand side
/// failed (e.g. a history lookup out of range). The components beyond `width` are carried
/// unchanged (their derivative must be 0), with error and dense coefficient 0.
pub fn dp5_step(
    f: &mut dyn FnMut(f64, &State) -> Option<State>,
    (t, y, f0): (f64, &State, &State),
    h: f64,
    width: Width,
) -> Option<(State, State, State, State)> {
    match width {
        Width::String => dp5_step_n::<4>(f, t, y, f0, h),
        Width::WithTop => dp5_step_n::<DIM>(f, t, y, f0, h),
    }
}

fn dp5_step_n<const N: usize>(
    f: &mut dyn FnMut(f64, &State) -> Option<State>,
    t: f64,
    y: &State,
    f0: &State,
    h: f64,
) -> Option<(State, State, State, State)> {
    let mut k = [[0.0; DIM]; 7];
    k[0] = *f0;
    for s in 1..7 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(s) {
            for i in 0..N {
                ys[i] += h * A[s][j] * kj[i];
            }
        }
        k[s] = f(t + C[s] * h, &ys)?;
        debug_assert!(
            k[s][N..].iter().all(|&d| d == 0.0),
            "a component beyond the step's width moves"
        );
    }
    let mut y_new = *y;
    let mut err = [0.0; DIM];
    let mut r = [0.0; DIM];
    for i in 0..N {
        for s in 0..7 {
            y_new[i] += h * B[s] * k[s][i];
            err[i] += h * (B[s] - B_STAR[s]) * k[s][i];
            r[i] += h * D[s] * k[s][i];
        }
    }
    // FSAL: the 7th stage is f(t + h, y_new)
    Some((y_new, k[6], err, r))
}

/// The Peano kernels of the 5th-order weights at σ ∈ [0, 1], [K₃(σ), K₄(σ), A(σ)].
///
/// Kₖ(σ) is the error ∫₀¹g − Σbᵢg(cᵢ) of one step of y′ = g(t) of unit length for the g whose
/// k-th derivative jumps by 1 at σ, g = (t − σ)₊ᵏ/k!: (1 − σ)ᵏ⁺¹/(k + 1)! − Σbᵢ(cᵢ − σ)₊ᵏ/k!.
/// The weights are exact on quartics, so K₃ and K₄ vanish at both ends, and a step of length
/// h over a g whose g‴ and g⁗ jump by J₃, J₄ at σⱼ and whose g⁽⁵⁾ is piecewise constant errs
/// by Σⱼ(h⁴J₃K₃(σⱼ) + h⁵J₄K₄(σⱼ)) + h⁶∫K₄g⁽⁵⁾, with ∫K₄ over [σ_a, σ_b] = A(σ_b) − A(σ_a),
/// A(σ) = −(1 − σ)⁶/720 + Σbᵢ(cᵢ − σ)₊⁵/120 (A(1) = 0, A(0) = [`PEANO_A0`]).
/// |K₃| ≤ 1.2e-4, |K₄| ≤ 1.4e-5, ∫₀¹K₄ = 1.5e-6.
pub fn peano(sigma: f64) -> [f64; 3] {
    let u = 1.0 - sigma;
    let (u2, u4) = (u * u, u * u * u * u);
    let mut k = [
        u4 * (1.0 / 24.0),
        u4 * u * (1.0 / 120.0),
        -u4 * u2 * (1.0 / 720.0),
    ];
    for ((b, c), w) in B.iter().zip(C.iter()).zip(PEANO_WEIGHTS.iter()) {
        if *c > sigma && *b != 0.0 {
            let d = c - sigma;
            let d3 = d * d * d;
            k[0] -= w[0] * d3;
            k[1] -= w[1] * d3 * d;
            k[2] += w[2] * d3 * d * d;
        }
    }
    k
}

/// bᵢ/3!, bᵢ/4!, bᵢ/5! of [`peano`] (a division per term was most of its cost).
const PEANO_WEIGHTS: [[f64; 3]; 7] = {
    let mut w = [[0.0; 3]; 7];
    let mut i = 0;
    while i < 7 {
        w[i] = [B[i] / 6.0, B[i] / 24.0, B[i] / 120.0];
        i += 1;
    }
    w
};

/// A(0) of [`peano`]: −∫₀¹K₄ = Σbᵢcᵢ⁵/120 − 1/720.
pub const PEANO_A0: f64 = {
    let mut a = -1.0 / 720.0;
    let mut i = 0;
    while i < 7 {
        let c = C[i];
        a += B[i] * c * c * c * c * c / 120.0;
        i += 1;
    }
    a
};

/// The continuous extension of a Dormand–Prince step at fraction s ∈ [0, 1], from its start
/// (y0, f0), its end (y1, f1) and the dense coefficient `r` of [`dp5_step`] (Hairer's
/// CONTD5): y0 + s(Δ + (1 − s)(hf0 − Δ + s(2Δ − hf0 − hf1 + (1 − s)r))), Δ = y1 − y0; with
/// r = 0 it is the cubic Hermite [`hermite`]. Its error is O(h⁵) per step with a smaller
/// constant. The components beyond `width` are y0's.
pub fn dense(
    (y0, f0): (&State, &State),
    (y1, f1): (&State, &State),
    r: &State,
    h: f64,
    s: f64,
    width: Width,
) -> State {
    Dense::new((y0, f0), (y1, f1), r, h, width).at(s)
}

/// [`dense`] as coefficients in s, computed once per step and read at each fraction (a step's
/// event probes, quadrature points and end): the same arithmetic, so the same bits.
#[derive(Debug, Clone, Copy)]
pub struct Dense {
    y0: State,
    /// Δ = y1 − y0, c₃ = hf0 − Δ, c₄ = Δ − hf1 − c₃, and r.
    d: State,
    c3: State,
    c4: State,
    r: State,
    width: Width,
}

impl Dense {
    /// The continuous extension of the step from (y0, f0) to (y1, f1) of length `h` with dense
    /// coefficient `r` ([`dense`]).
    pub fn new(
        (y0, f0): (&State, &State),
        (y1, f1): (&State, &State),
        r: &State,
        h: f64,
        width: Width,
    ) -> Self {
        let mut e = Self {
            y0: *y0,
            d: [0.0; DIM],
            c3: [0.0; DIM],
            c4: [0.0; DIM],
            r: *r,
            width,
        };
        let n = match width {
            Width::String => 4,
            Width::WithTop => DIM,
        };
        for i in 0..n {
            let d = y1[i] - y0[i];
            let c3 = h * f0[i] - d;
            (e.d[i], e.c3[i], e.c4[i]) = (d, c3, d - h * f1[i] - c3);
        }
        e
    }

    /// The state at fraction `s` of the step.
    pub fn at(&self, s: f64) -> State {
        match self.width {
            Width::String => self.at_n::<4>(s),
            Width::WithTop => self.at_n::<DIM>(s),
        }
    }

    /// Component `i` of the state at fraction `s` (bit for bit [`Self::at`]'s).
    pub fn component(&self, i: usize, s: f64) -> f64 {
        let (d, c3, c4, r) = (self.d[i], self.c3[i], self.c4[i], self.r[i]);
        let s1 = 1.0 - s;
        self.y0[i] + s * (d + s1 * (c3 + s * (c4 + s1 * r)))
    }

    fn at_n<const N: usize>(&self, s: f64) -> State {
        let mut out = self.y0;
        let s1 = 1.0 - s;
        for i in 0..N {
            let (d, c3, c4, r) = (self.d[i], self.c3[i], self.c4[i], self.r[i]);
            out[i] = self.y0[i] + s * (d + s1 * (c3 + s * (c4 + s1 * r)));
        }
        out
    }
}

/// Cubic Hermite interpolation of the state over a step, from values and derivatives at both
/// ends (4th-order dense output), at fraction s ∈ [0, 1].
pub fn hermite(y0: &State, f0: &State, y1: &State, f1: &State, h: f64, s: f64) -> State {
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    let mut out = [0.0; DIM];
    for i in 0..DIM {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y″ = −y as a first-order system in the first two components.
    fn oscillator(_t: f64, y: &State) -> Option<State> {
        let mut d = [0.0; DIM];
        (d[0], d[1]) = (y[1], -y[0]);
        Some(d)
    }

    #[test]
    fn fifth_order_on_the_harmonic_oscillator() {
        // y'' = −y from (1, 0): error at t = 5 falls by 2⁵ per halving of the step.
        let mut f = oscillator;
        let run = |n: usize, f: &mut dyn FnMut(f64, &State) -> Option<State>| {
            let h = 5.0 / n as f64;
            let mut y = [0.0; DIM];
            y[0] = 1.0;
            let mut fy = f(0.0, &y).unwrap();
            for k in 0..n {
                let (yn, fn_, _, _) =
                    dp5_step(f, (k as f64 * h, &y, &fy), h, Width::String).unwrap();
                y = yn;
                fy = fn_;
            }
            ((y[0] - 5f64.cos()).powi(2) + (y[1] + 5f64.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (run(50, &mut f), run(100, &mut f));
        let order = (e1 / e2).log2();
        assert!((order - 5.0).abs() < 0.3, "order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn near_its_end_the_continuous_extension_is_as_accurate_as_a_step_of_its_own() {
        // y'' = −y from (1, 0): the extension takes the trial's end value and derivative, so
        // towards the end its own interpolation error falls as (1 − s)² and what is left is
        // the end's error: at an aimed trial's breaking point, s = 1/1.01, it is as accurate
        // as a trial of its own to the point, to the (1.01)⁶ of a 5th-order method's local
        // error (the stepper's `ENDS_ON_EXTENSION`)
        let mut f = oscillator;
        let err = |y: &State, t: f64| ((y[0] - t.cos()).powi(2) + (y[1] + t.sin()).powi(2)).sqrt();
        for h in [0.4, 0.2, 0.1] {
            let mut y0 = [0.0; DIM];
            y0[0] = 1.0;
            let f0 = f(0.0, &y0).unwrap();
            let (y1, f1, _, r) = dp5_step(&mut f, (0.0, &y0, &f0), h, Width::String).unwrap();
            let s = 1.0 / 1.01;
            let mid = err(
                &dense((&y0, &f0), (&y1, &f1), &r, h, 0.5, Width::String),
                0.5 * h,
            );
            let near_end = err(
                &dense((&y0, &f0), (&y1, &f1), &r, h, s, Width::String),
                s * h,
            );
            let (own, _, _, _) = dp5_step(&mut f, (0.0, &y0, &f0), s * h, Width::String).unwrap();
            let own = err(&own, s * h);
            let end = err(&y1, h);
            // it errs as the trial's end does, not as mid-step (the interpolation enters with
            // (1 − s)², 1e-4 of it)...
            assert!(
                (near_end - end).abs() <= 1e-2 * end && near_end < 0.5 * mid,
                "h = {h}: {near_end:e} vs the end's {end:e} and mid-step {mid:e}"
            );
            // ...which is a trial 1 % longer than one to the point: (1.01)⁶ its local error
            assert!(
                near_end <= 1.01f64.powi(6) * own,
                "h = {h}: {near_end:e} vs its own trial's {own:e}"
            );
        }
    }

    #[test]
    fn continuous_extension_is_more_accurate_than_hermite() {
        // y'' = −y: the midpoint of one step of size h from (1, 0). The dense output's error
        // falls as h⁵ (local) and is far below the cubic Hermite's; a wrong coefficient of D
        // would leave only the Hermite's accuracy.
        let mut f = oscillator;
        let mut errs = vec![];
        for h in [0.4, 0.2, 0.1] {
            let mut y0 = [0.0; DIM];
            y0[0] = 1.0;
            let f0 = f(0.0, &y0).unwrap();
            let (y1, f1, _, r) = dp5_step(&mut f, (0.0, &y0, &f0), h, Width::String).unwrap();
            let mut worst = (0.0f64, 0.0f64);
            for s in [0.25, 0.5, 0.75] {
                let want = (s * h).cos();
                let d = dense((&y0, &f0), (&y1, &f1), &r, h, s, Width::String)[0];
                let c = hermite(&y0, &f0, &y1, &f1, h, s)[0];
                worst = (worst.0.max((d - want).abs()), worst.1.max((c - want).abs()));
            }
            assert!(
                worst.0 < 0.05 * worst.1,
                "h = {h}: dense {:e}, hermite {:e}",
                worst.0,
                worst.1
            );
            errs.push(worst.0);
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 4.7, "order {order}: {errs:?}");
        }
    }

    #[test]
    fn the_string_width_steps_its_four_components_as_the_full_width_does() {
        // the oscillator in the first two components and a constant in the fifth (derivative
        // 0, as a rigid top's states): both widths give the same bits in the first four, the
        // fifth is carried, and the full width would move a fifth component that does move
        let mut f = oscillator;
        let mut y0 = [0.0; DIM];
        (y0[0], y0[1], y0[4]) = (1.0, 0.3, 0.7);
        let f0 = f(0.0, &y0).unwrap();
        let h = 0.3;
        let (ys, fs, es, rs) = dp5_step(&mut f, (0.0, &y0, &f0), h, Width::String).unwrap();
        let (yw, fw, ew, rw) = dp5_step(&mut f, (0.0, &y0, &f0), h, Width::WithTop).unwrap();
        assert_eq!((ys, fs, es, rs), (yw, fw, ew, rw));
        assert_eq!(ys[4], 0.7);
        for s in [0.0, 0.3, 0.77, 1.0] {
            let a = dense((&y0, &f0), (&ys, &fs), &rs, h, s, Width::String);
            let b = dense((&y0, &f0), (&yw, &fw), &rw, h, s, Width::WithTop);
            assert_eq!(a, b, "s = {s}");
        }
        // y5′ = 1 moves under the full width only
        let mut g = |t: f64, y: &State| {
            let mut d = oscillator(t, y)?;
            d[5] = 1.0;
            Some(d)
        };
        let g0 = g(0.0, &y0).unwrap();
        let (yw, ..) = dp5_step(&mut g, (0.0, &y0, &g0), h, Width::WithTop).unwrap();
        assert!((yw[5] - h).abs() < 1e-15, "{}", yw[5]);
    }

    #[test]
    fn the_peano_kernels_are_the_error_of_a_step_on_a_spline() {
        // one step of y′ = g(t) over [0, 1] integrates g by the weights b at the nodes c: its
        // error on g = (t − σ)₊ᵏ/k! is Kₖ(σ) (k = 3, 4), and on a g whose fifth derivative is
        // 1 on [σ_a, σ_b] only, ((t − σ_a)₊⁵ − (t − σ_b)₊⁵)/120, it is A(σ_b) − A(σ_a)
        let plus = |t: f64, s: f64, k: i32| if t > s { (t - s).powi(k) } else { 0.0 };
        let step = |g: &dyn Fn(f64) -> f64| {
            let mut f = |t: f64, _: &State| {
                let mut d = [0.0; DIM];
                d[0] = g(t);
                Some(d)
            };
            let y0 = [0.0; DIM];
            let f0 = f(0.0, &y0).unwrap();
            dp5_step(&mut f, (0.0, &y0, &f0), 1.0, Width::String)
                .unwrap()
                .0[0]
        };
        for sigma in [0.05, 0.25, 0.5, 0.56, 0.85, 0.95] {
            let k = peano(sigma);
            let e3 = (1.0 - sigma).powi(4) / 24.0 - step(&|t| plus(t, sigma, 3) / 6.0);
            let e4 = (1.0 - sigma).powi(5) / 120.0 - step(&|t| plus(t, sigma, 4) / 24.0);
            assert!((e3 - k[0]).abs() < 1e-16, "K3({sigma}) {} vs {e3:e}", k[0]);
            assert!((e4 - k[1]).abs() < 1e-17, "K4({sigma}) {} vs {e4:e}", k[1]);
        }
        for (a, b) in [(0.0, 1.0), (0.1, 0.4), (0.3, 0.9), (0.6, 1.0)] {
            let g = |t: f64| (plus(t, a, 5) - plus(t, b, 5)) / 120.0;
            let exact = ((1.0 - a).powi(6) - (1.0 - b).powi(6)) / 720.0;
            let e = exact - step(&g);
            let ka = if a == 0.0 { PEANO_A0 } else { peano(a)[2] };
            let kb = if b == 1.0 { 0.0 } else { peano(b)[2] };
            assert!(
                (e - (kb - ka)).abs() < 1e-18,
                "[{a}, {b}]: {e:e} vs {:e}",
                kb - ka
            );
        }
        // the kernels' largest values quoted in the docs, on a fine sampling
        let (mut k3, mut k4) = (0.0f64, 0.0f64);
        for i in 0..=20_000 {
            let k = peano(f64::from(i) / 2e4);
            (k3, k4) = (k3.max(k[0].abs()), k4.max(k[1].abs()));
        }
        assert!(k3 <= 1.2e-4 && k3 > 1.1e-4, "|K3| up to {k3:e}");
        assert!(k4 <= 1.4e-5 && k4 > 1.3e-5, "|K4| up to {k4:e}");
        // A(0) by its closed form, and the kernels' sizes quoted in the docs
        assert!(
            (peano(0.0)[2] - PEANO_A0).abs() < 1e-18,
            "{:e} vs {PEANO_A0:e}",
            peano(0.0)[2]
        );
        assert!((-PEANO_A0 - 1.543e-6).abs() < 1e-9, "{}", -PEANO_A0);
    }
}
