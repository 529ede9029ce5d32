//! The tracking form: references against finite differences, errors against the formula, and
//! the nearest-point search against analytic nearest points and a brute-force scan.

use trajscale::{
    Boundary, Error, ErrorMetric, JointSpace, Measurement, Mode, NearestConfig, Path, PiecewisePath, Policy, RateMode,
    Reference, ScalerConfig, Status, TaskMap, Tick, TimeScaler, TrackingScaler,
};

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn semi(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> Policy {
    Policy::SemiConstant { e1, e2, speedup, slowdown }
}

fn spline(rng: &mut Rng, n: usize, dof: usize) -> PiecewisePath {
    let mut times = vec![0.0];
    for _ in 1..n {
        let last = *times.last().unwrap();
        times.push(last + rng.uniform(0.8, 1.2));
    }
    let points: Vec<f64> = (0..n * dof).map(|_| rng.uniform(-1.0, 1.0)).collect();
    PiecewisePath::spline(&times, &points, dof, Boundary::Clamped).unwrap()
}

fn tracker(
    path: PiecewisePath,
    cfg: ScalerConfig,
    scale: f64,
    nearest: Option<NearestConfig>,
) -> TrackingScaler<PiecewisePath, JointSpace> {
    let dof = path.dof();
    let cfg = ScalerConfig { duration: path.duration(), ..cfg };
    let metric = ErrorMetric::new(JointSpace { dof }, scale).unwrap();
    TrackingScaler::new(path, TimeScaler::new(cfg).unwrap(), metric, nearest).unwrap()
}

fn eval(path: &impl Path, s: f64) -> Vec<f64> {
    let n = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval(s, &mut q, &mut dq, &mut ddq);
    q
}

fn norm(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(|x| x * x).sum::<f64>().sqrt()
}

struct Sample {
    tick: Tick,
    q: Vec<f64>,
    dq: Vec<f64>,
    ddq: Vec<f64>,
}

/// Runs a scaled motion at tick h, alternating a small and a large error every second, and
/// compares dq_ref, ddq_ref with central differences of q_ref at ticks whose stencil has no check,
/// no start or end of a rate ramp and no knot of the spline. Returns the largest |θ'·ȧ| seen at a
/// compared tick (the slew term of ddq_ref).
fn finite_difference_run(rate_slew: Option<f64>, mode: Mode) -> (usize, f64) {
    let mut rng = Rng::new(5);
    let path = spline(&mut rng, 8, 3);
    let knots = path.knots().to_vec();
    // The path is cubic per segment, so with a constant rate q_ref(t) is a cubic and the central
    // difference of dq has error h²·a³·|θ'''|/6: with h = 2.5e-4 and a ≤ 2 that is ≈ 1e-7·|θ'''|.
    let cfg = ScalerConfig {
        mode,
        rate: RateMode::from_keys(rate_slew, None, None).unwrap(),
        max_rate: 2.0,
        ..ScalerConfig::new(1.0, 0.25, semi(0.5, 10.0, 1.3, 0.6))
    };
    let mut tr = tracker(path, cfg, 1.0, None);
    let h = 2.5e-4;
    let mut out = Reference::new(3);
    let mut samples = Vec::new();
    for i in 0..1_000_000 {
        let t = i as f64 * h;
        // Measured q: the last reference, shifted by 0 (e = 0: speed up) or 0.3 (e ≈ 52 %: slow down).
        let shift = if (t as u64).is_multiple_of(2) { 0.0 } else { 0.3 };
        let q: Vec<f64> = out.q.iter().map(|v| v + shift).collect();
        let tick = tr.update(t, &q, &mut out).unwrap();
        samples.push(Sample { tick, q: out.q.clone(), dq: out.dq.clone(), ddq: out.ddq.clone() });
        if tick.status == Status::Finished {
            break;
        }
    }
    assert_eq!(samples.last().unwrap().tick.status, Status::Finished);
    assert!(samples.iter().filter(|s| s.tick.checked).count() > 20, "the run must contain checks");
    let mut compared = 0;
    let mut slew_term: f64 = 0.0;
    for k in 1..samples.len() - 1 {
        let (a, b, c) = (&samples[k - 1], &samples[k], &samples[k + 1]);
        if a.tick.checked || b.tick.checked || c.tick.checked || c.tick.status != Status::Working {
            continue;
        }
        if a.tick.rate_dot != b.tick.rate_dot || b.tick.rate_dot != c.tick.rate_dot {
            continue;
        }
        if knots.iter().any(|&kn| kn >= a.tick.s - 1e-12 && kn <= c.tick.s + 1e-12) {
            continue;
        }
        compared += 1;
        for j in 0..3 {
            let dq_fd = (c.q[j] - a.q[j]) / (2.0 * h);
            let ddq_fd = (c.q[j] - 2.0 * b.q[j] + a.q[j]) / (h * h);
            assert!(
                (b.dq[j] - dq_fd).abs() <= 1e-5 * (1.0 + dq_fd.abs()),
                "dq at t≈{}: {} vs FD {dq_fd}",
                k as f64 * h,
                b.dq[j]
            );
            assert!(
                (b.ddq[j] - ddq_fd).abs() <= 1e-4 * (1.0 + ddq_fd.abs()),
                "ddq at t≈{}: {} vs FD {ddq_fd}",
                k as f64 * h,
                b.ddq[j]
            );
            // θ'(s) = dq / a; the slew term is θ'·ȧ.
            slew_term = slew_term.max((b.dq[j] / b.tick.rate * b.tick.rate_dot).abs());
        }
    }
    (compared, slew_term)
}

#[test]
fn reference_derivatives_match_finite_differences_without_slew() {
    for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        let (compared, slew_term) = finite_difference_run(None, mode);
        assert!(compared > 2000, "{mode:?}: only {compared} ticks compared");
        assert_eq!(slew_term, 0.0);
    }
}

#[test]
fn reference_derivatives_match_finite_differences_with_slew() {
    for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        let (compared, slew_term) = finite_difference_run(Some(2.0), mode);
        assert!(compared > 2000, "{mode:?}: only {compared} ticks compared");
        // The θ'·ȧ term is far above the FD tolerance, so leaving it out would fail the check.
        assert!(slew_term > 0.05, "{mode:?}: the ramp term was never exercised ({slew_term})");
    }
}

/// Hand values. Path: quintic [0, 0] → [1, 2] over T = 2. The check at t = 0.5 has s_c = 0.5,
/// τ = 0.25, σ = 0.103515625, so θ(s_c) = [0.103515625, 0.20703125]. Measured q = [0.3, −0.1],
/// scale 0.5: e = 100·‖q − θ(s_c)‖/0.5 = 200·hypot(0.196484375, −0.30703125) ≈ 72.9 % ≥ e2 →
/// slowdown 0.77: T = 2/0.77, a = 1.5/(2/0.77 − 0.5).
#[test]
fn joint_space_error_is_percent_of_scale() {
    let path = PiecewisePath::quintic(&[0.0, 0.0], &[1.0, 2.0], 2.0).unwrap();
    let cfg = ScalerConfig::new(2.0, 0.5, semi(0.5, 10.0, 1.05, 0.77));
    let mut tr = tracker(path, cfg, 0.5, None);
    let mut out = Reference::new(2);
    assert!(tr.last_error().is_nan(), "no error before the first check");
    tr.update(0.0, &[0.0, 0.0], &mut out).unwrap();
    tr.update(0.25, &[5.0, 5.0], &mut out).unwrap();
    assert!(tr.last_error().is_nan(), "no check yet, nothing measured");
    let tick = tr.update(0.5, &[0.3, -0.1], &mut out).unwrap();
    assert!(tick.checked);
    let want = 200.0 * (0.3f64 - 0.103515625).hypot(-0.1 - 0.20703125);
    assert!((tr.last_error() - want).abs() < 1e-12, "{} vs {want}", tr.last_error());
    assert!((out.q[0] - 0.103515625).abs() < 1e-15 && (out.q[1] - 0.20703125).abs() < 1e-15);
    assert!((tick.rate - 1.5 / (2.0 / 0.77 - 0.5)).abs() < 1e-14);
    // Between checks the error is not re-measured.
    tr.update(0.6, &[9.0, 9.0], &mut out).unwrap();
    assert_eq!(tr.last_error(), want);
}

/// A task map (linear, 2 joints → 3 coordinates): p = (2·q0, q0 + q1, −q1).
struct Lin;

impl TaskMap for Lin {
    fn dof(&self) -> usize {
        2
    }
    fn dim(&self) -> usize {
        3
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        out[0] = 2.0 * q[0];
        out[1] = q[0] + q[1];
        out[2] = -q[1];
    }
}

#[test]
fn task_space_error_uses_the_map() {
    let path = PiecewisePath::quintic(&[0.0, 0.0], &[1.0, 2.0], 2.0).unwrap();
    let cfg = ScalerConfig::new(2.0, 0.5, semi(0.5, 10.0, 1.05, 0.77));
    let metric = ErrorMetric::new(Lin, 2.0).unwrap();
    let mut tr = TrackingScaler::new(path, TimeScaler::new(cfg).unwrap(), metric, None).unwrap();
    let mut out = Reference::new(2);
    tr.update(0.0, &[0.0, 0.0], &mut out).unwrap();
    tr.update(0.5, &[0.3, -0.1], &mut out).unwrap();
    let r = [0.103515625, 0.20703125];
    let d = [2.0 * (0.3 - r[0]), (0.3 - 0.1) - (r[0] + r[1]), -(-0.1 - r[1])];
    let want = 100.0 * norm(d) / 2.0;
    assert!((tr.last_error() - want).abs() < 1e-12, "{} vs {want}", tr.last_error());
    // The measured point given directly; the check at t = 1 measures against s = 0.5 + a·0.5
    // with the rate a set at the previous check.
    let s = 0.5 + 0.5 * tr.scaler().rate();
    let p = [0.5, 0.0, -1.0];
    let tick = tr.update_with_point(1.0, &p, &mut out).unwrap();
    assert!(tick.checked);
    assert!((tick.s - s).abs() < 1e-14);
    let r = eval(tr.path(), s);
    let want = 100.0 * norm([p[0] - 2.0 * r[0], p[1] - r[0] - r[1], p[2] + r[1]]) / 2.0;
    assert!((tr.last_error() - want).abs() < 1e-12, "{} vs {want}", tr.last_error());
}

#[test]
fn finished_holds_the_end_point_at_rest() {
    let mut rng = Rng::new(9);
    let path = spline(&mut rng, 6, 7);
    let end = eval(&path, path.duration());
    let cfg = ScalerConfig::new(1.0, 0.1, semi(0.5, 10.0, 1.05, 0.77));
    let mut tr = tracker(path, cfg, 1.0, None);
    let mut out = Reference::new(7);
    let mut finished_at = None;
    for i in 0..100_000 {
        let t = i as f64 * 0.01;
        let q = out.q.clone();
        let tick = tr.update(t, &q, &mut out).unwrap();
        if tick.status == Status::Finished {
            finished_at.get_or_insert(i);
            assert_eq!(out.q, end, "holds the end point");
            assert!(out.dq.iter().chain(&out.ddq).all(|&v| v == 0.0), "at rest: {:?} {:?}", out.dq, out.ddq);
            if i > finished_at.unwrap() + 50 {
                break;
            }
        }
    }
    assert!(finished_at.is_some());
    // An ignored clock after the end returns the same.
    let tick = tr.update(f64::NAN, &end, &mut out).unwrap();
    assert_eq!(tick.status, Status::ClockIgnored);
    assert_eq!(out.q, end);
    assert!(out.dq.iter().chain(&out.ddq).all(|&v| v == 0.0));
}

#[test]
fn bad_clock_returns_the_last_reference() {
    let mut rng = Rng::new(2);
    let path = spline(&mut rng, 5, 2);
    let cfg =
        ScalerConfig { rate: RateMode::Slew { rate: 1.0 }, ..ScalerConfig::new(1.0, 0.2, semi(0.5, 10.0, 1.05, 0.5)) };
    let mut tr = tracker(path, cfg, 1.0, None);
    let mut out = Reference::new(2);
    for i in 0..=30 {
        tr.update(i as f64 * 0.01, &[5.0, 5.0], &mut out).unwrap();
    }
    let last = out.clone();
    for t in [0.1, f64::NAN, f64::NEG_INFINITY, f64::INFINITY] {
        let mut again = Reference::new(2);
        let tick = tr.update(t, &[0.0, 0.0], &mut again).unwrap();
        assert_eq!(tick.status, Status::ClockIgnored);
        assert_eq!(again, last, "t = {t}");
    }
}

#[test]
fn non_finite_measurement_slows_down_and_stays_finite() {
    let mut rng = Rng::new(4);
    let path = spline(&mut rng, 5, 2);
    let cfg = ScalerConfig { mode: Mode::Absolute, ..ScalerConfig::new(1.0, 0.5, semi(0.5, 10.0, 1.05, 0.77)) };
    let mut tr = tracker(path, cfg, 1.0, Some(NearestConfig::default()));
    let mut out = Reference::new(2);
    tr.update(0.0, &[0.0, 0.0], &mut out).unwrap();
    for q in [[f64::NAN, 0.0], [f64::INFINITY, 0.0], [0.0, f64::NEG_INFINITY]] {
        let tick = tr.update(0.5, &q, &mut out).unwrap();
        let _ = tick;
    }
    let tick = tr.update(1.0, &[f64::NAN, 1.0], &mut out).unwrap();
    assert!(tick.checked);
    assert_eq!(tick.rate, 0.77, "the slowest factor");
    assert!(out.q.iter().chain(&out.dq).chain(&out.ddq).all(|v| v.is_finite()));
    assert!(tr.last_error().is_nan());
}

// ----------------------------------------------------------------------------------------------
// Nearest point

/// Straight line in joint space, 3 joints: θ(s) = A + Δ·σ(s/T) with the min-jerk σ. For
/// p = θ(s*) + d·n with n ⊥ Δ, the nearest point of the segment is θ(s*) (σ is monotone), at
/// distance |d|, so the error is 100·|d|/scale.
fn line() -> (PiecewisePath, [f64; 3], [f64; 3]) {
    let (a, b) = ([0.5, -1.0, 0.0], [3.5, -2.0, 2.0]);
    (PiecewisePath::quintic(&a, &b, 4.0).unwrap(), a, b)
}

/// A unit vector perpendicular to Δ = (3, −1, 2): (1, 1, −1)/√3 (3 − 1 − 2 = 0).
const PERP: [f64; 3] = [0.577_350_269_189_625_8, 0.577_350_269_189_625_8, -0.577_350_269_189_625_8];

fn near(path: &impl Path, s: f64, d: f64) -> Vec<f64> {
    eval(path, s).iter().zip(PERP).map(|(q, n)| q + d * n).collect()
}

/// The s in [lo, hi] of the nearest of `count + 1` evenly spaced path points.
fn brute_force(path: &impl Path, p: &[f64], lo: f64, hi: f64, count: usize) -> f64 {
    (0..=count)
        .map(|i| lo + (hi - lo) * i as f64 / count as f64)
        .map(|s| (norm(eval(path, s).iter().zip(p).map(|(a, b)| a - b)), s))
        .fold((f64::INFINITY, f64::NAN), |best, c| if c.0 < best.0 { c } else { best })
        .1
}

fn nearest_tracker(
    path: PiecewisePath,
    back: f64,
    ahead: f64,
    samples: usize,
) -> TrackingScaler<PiecewisePath, JointSpace> {
    let cfg = ScalerConfig::new(1.0, 0.5, semi(0.5, 10.0, 1.05, 0.77));
    tracker(path, cfg, 0.5, Some(NearestConfig { back, ahead, samples }))
}

fn found(m: Measurement) -> f64 {
    m.s_c.expect("the nearest point's s")
}

#[test]
fn nearest_point_on_a_straight_line() {
    let (path, _, _) = line();
    let mut tr = nearest_tracker(path.clone(), 0.0, f64::INFINITY, 1000);
    for &s_star in &[0.8, 1.37, 2.0, 2.9, 3.3] {
        for &d in &[0.0, 0.05, -0.3] {
            let p = near(&path, s_star, d);
            let m = tr.measure_point(0.0, &p).unwrap();
            let s = found(m);
            assert!((s - s_star).abs() < 1e-6, "s* = {s_star}, d = {d}: found {s}");
            // At d = 0 the distance grows like |θ'|·|s − s*| (|θ'| ≤ 1.8 here), so |s − s*| < 1e-7
            // allows 200·1.8e-7 ≈ 4e-5 %; for d ≠ 0 it grows quadratically.
            assert!((m.error - 100.0 * d.abs() / 0.5).abs() < 4e-5, "error {} vs {}", m.error, 200.0 * d.abs());
            let bf = brute_force(&path, &p, 0.0, 4.0, 400_000);
            assert!((s - bf).abs() <= 2e-5, "brute force {bf} vs {s}");
        }
    }
}

/// Circle of radius R = 0.8 about c = (0.2, −0.1) in joint space, θ(s) = c + R(cos s, sin s) for
/// s ∈ [0, 4.5] (less than a full turn), given as a sampled path with the exact derivatives. A
/// point at angle φ and radius r is nearest to θ(φ): ‖p − θ(s)‖² = R² + r² − 2Rr·cos(s − φ).
#[test]
fn nearest_point_on_a_circle() {
    let (r0, c) = (0.8, [0.2, -0.1]);
    let n = 451;
    let s: Vec<f64> = (0..n).map(|i| 4.5 * i as f64 / (n - 1) as f64).collect();
    let (mut q, mut dq, mut ddq) = (vec![], vec![], vec![]);
    for &si in &s {
        q.extend([c[0] + r0 * si.cos(), c[1] + r0 * si.sin()]);
        dq.extend([-r0 * si.sin(), r0 * si.cos()]);
        ddq.extend([-r0 * si.cos(), -r0 * si.sin()]);
    }
    let path = PiecewisePath::sampled(&s, &q, &dq, &ddq, 2).unwrap();
    let mut tr = nearest_tracker(path.clone(), 0.0, f64::INFINITY, 2000);
    for &phi in &[0.3f64, 1.0, 2.2, 3.1, 4.0] {
        for &r in &[0.4, 0.75, 1.3] {
            let p = [c[0] + r * phi.cos(), c[1] + r * phi.sin()];
            let m = tr.measure_point(0.0, &p).unwrap();
            let got = found(m);
            assert!((got - phi).abs() < 1e-6, "φ = {phi}, r = {r}: found {got}");
            assert!((m.error - 100.0 * (r - r0).abs() / 0.5).abs() < 1e-6, "error {}", m.error);
            let bf = brute_force(&path, &p, 0.0, 4.5, 450_000);
            assert!((got - bf).abs() <= 2e-5, "brute force {bf} vs {got}");
        }
    }
}

/// The search window [s_c − back, min(s_c + ahead, T)] is respected: on the straight line the
/// distance falls monotonically towards s*, so the nearest point of a window that excludes s* is
/// the window's end towards s*.
#[test]
fn nearest_search_window_is_respected() {
    let (path, _, _) = line();
    let cases = [
        // (back, ahead, s_c, s*, expected)
        (0.0, 1.0, 0.5, 3.0, 1.5),
        (0.0, f64::INFINITY, 2.5, 1.0, 2.5),
        (0.7, f64::INFINITY, 2.5, 1.0, 1.8),
        (0.7, f64::INFINITY, 2.5, 2.1, 2.1),
        (10.0, f64::INFINITY, 2.0, 0.6, 0.6),
        (0.0, 100.0, 3.0, 3.7, 3.7),
        (0.5, 0.25, 2.0, 3.9, 2.25),
        (0.5, 0.25, 2.0, 0.2, 1.5),
        (0.0, 0.0, 2.0, 3.0, 2.0),
    ];
    for (back, ahead, s_c, s_star, want) in cases {
        let mut tr = nearest_tracker(path.clone(), back, ahead, 1000);
        let p = near(&path, s_star, 0.1);
        let got = found(tr.measure_point(s_c, &p).unwrap());
        let (lo, hi) = ((s_c - back).max(0.0), (s_c + ahead).min(4.0));
        assert!(got >= lo && got <= hi, "{got} outside [{lo}, {hi}]");
        assert!((got - want).abs() < 1e-6, "back {back}, ahead {ahead}, s_c {s_c}, s* {s_star}: {got} vs {want}");
        let bf = brute_force(&path, &p, lo, hi, 100_000);
        assert!((got - bf).abs() <= 2.0 * (hi - lo) / 100_000.0 + 1e-9, "brute force {bf} vs {got}");
    }
}

/// In the loop: at a check the reference jumps to the robot's nearest point (here ahead of it)
/// and continues from there; with back = 0 a robot behind the reference does not pull it back.
#[test]
fn nearest_point_moves_the_reference_at_checks() {
    let (path, _, _) = line();
    let mut tr = nearest_tracker(path.clone(), 0.0, f64::INFINITY, 1000);
    let mut out = Reference::new(3);
    tr.update(0.0, &near(&path, 0.0, 0.0), &mut out).unwrap();
    let p = near(&path, 2.0, 0.001);
    let tick = tr.update(0.5, &p, &mut out).unwrap();
    assert!(tick.checked);
    assert!((tick.s - 2.0).abs() < 1e-6, "jumped to {}", tick.s);
    let want = eval(&path, 2.0);
    assert!(out.q.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-6));
    // Error 100·0.001/0.5 = 0.2 % < e1: speed up. Total mode: T = 4/1.05, a = 2/(4/1.05 − 0.5).
    assert!((tr.last_error() - 0.2).abs() < 1e-9);
    assert!((tick.rate - 2.0 / (4.0 / 1.05 - 0.5)).abs() < 1e-6);
    let tick = tr.update(0.75, &p, &mut out).unwrap();
    assert!((tick.s - (2.0 + 0.25 * tick.rate)).abs() < 1e-6);
    // Behind the reference: it stays.
    let s_before = tr.update(0.99, &p, &mut out).unwrap().s;
    let behind = near(&path, 0.3, 0.0);
    let tick = tr.update(1.0, &behind, &mut out).unwrap();
    assert!(tick.checked);
    assert!(tick.s >= s_before, "{} < {s_before}", tick.s);
}

#[test]
fn construction_and_size_errors_name_the_field() {
    let (path, _, _) = line();
    let cfg = ScalerConfig::new(4.0, 0.5, semi(0.5, 10.0, 1.05, 0.77));
    let metric = |dof| ErrorMetric::new(JointSpace { dof }, 1.0).unwrap();
    let sc = || TimeScaler::new(cfg).unwrap();
    let e = TrackingScaler::new(path.clone(), sc(), metric(2), None).unwrap_err();
    assert_eq!(e, Error::SizeMismatch { field: "error map dof", expected: 3, got: 2 });
    let other = TimeScaler::new(ScalerConfig { duration: 5.0, ..cfg }).unwrap();
    let e = TrackingScaler::new(path.clone(), other, metric(3), None).unwrap_err();
    assert!(matches!(e, Error::InvalidConfig { field: "duration", .. }), "{e:?}");
    for (nc, field) in [
        (NearestConfig { samples: 1, ..Default::default() }, "samples"),
        (NearestConfig { back: -1.0, ..Default::default() }, "back"),
        (NearestConfig { back: f64::NAN, ..Default::default() }, "back"),
        (NearestConfig { ahead: -0.5, ..Default::default() }, "ahead"),
        (NearestConfig { ahead: f64::NAN, ..Default::default() }, "ahead"),
    ] {
        let e = TrackingScaler::new(path.clone(), sc(), metric(3), Some(nc)).unwrap_err();
        assert_eq!(e.field(), field, "{nc:?}");
    }
    for scale in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = ErrorMetric::new(JointSpace { dof: 3 }, scale).unwrap_err();
        assert!(matches!(e, Error::InvalidConfig { field: "scale", .. }), "{e:?}");
    }
    let mut tr = TrackingScaler::new(path, sc(), metric(3), Some(NearestConfig::default())).unwrap();
    let mut out = Reference::new(3);
    assert_eq!(
        tr.update(0.0, &[0.0; 2], &mut out).unwrap_err(),
        Error::SizeMismatch { field: "q", expected: 3, got: 2 }
    );
    assert_eq!(
        tr.update_with_point(0.0, &[0.0; 4], &mut out).unwrap_err(),
        Error::SizeMismatch { field: "p", expected: 3, got: 4 }
    );
    assert_eq!(tr.measure_point(0.0, &[0.0; 1]).unwrap_err(), Error::SizeMismatch { field: "p", expected: 3, got: 1 });
    let mut bad = Reference::new(3);
    bad.q.pop();
    assert_eq!(tr.update(0.0, &[0.0; 3], &mut bad).unwrap_err().field(), "out.q");
    let mut bad = Reference::new(3);
    bad.dq.push(0.0);
    assert_eq!(tr.update(0.0, &[0.0; 3], &mut bad).unwrap_err().field(), "out.dq");
    let mut bad = Reference::new(3);
    bad.ddq.clear();
    assert_eq!(tr.update(0.0, &[0.0; 3], &mut bad).unwrap_err().field(), "out.ddq");
    // Failed calls did not advance anything.
    assert_eq!(tr.scaler().s(), 0.0);
    assert!(tr.update(0.0, &[0.0; 3], &mut out).is_ok());
}

#[test]
fn reset_restarts_the_motion() {
    let (path, a, _) = line();
    let mut tr = nearest_tracker(path, 0.0, f64::INFINITY, 100);
    let mut out = Reference::new(3);
    for i in 0..200 {
        tr.update(i as f64 * 0.01, &[9.0; 3], &mut out).unwrap();
    }
    assert!(tr.scaler().s() > 0.0 && !tr.last_error().is_nan());
    tr.reset();
    assert_eq!(tr.scaler().s(), 0.0);
    assert!(tr.last_error().is_nan());
    tr.update(0.0, &a, &mut out).unwrap();
    assert!(out.q.iter().zip(a).all(|(x, y)| (x - y).abs() < 1e-15));
}
