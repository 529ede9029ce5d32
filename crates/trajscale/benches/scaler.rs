//! Benchmarks of the per-tick core: `TimeScaler::update`, `TrackingScaler::update` for 2 and 7
//! joints on a 20-waypoint spline (also governed: jerk-limited rate, override and joint velocity
//! caps active; and with a check at every tick, semi-constant beside speed-aware), and one
//! nearest-point check on a 10,000-sample grid.
//!
//! Criterion reports the mean. Under `cargo bench` a second pass then times individual calls with
//! `std::time::Instant` (10⁶ updates, 10⁵ nearest checks) and prints mean, p50, p99, p99.9 and max
//! per call, with the timer's own overhead measured the same way.
//!
//! Run: `cargo bench -p trajscale --bench scaler`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, BenchmarkId, Criterion};
use trajscale::Governed;
use trajscale::{
    Boundary, ErrorMetric, JointSpace, Measurement, NearestConfig, Path, PiecewisePath, Policy, RateLimits, RateMode,
    Reference, ScalerConfig, SpeedAware, SpeedCaps, TimeScaler, TrackingScaler,
};

const WAYPOINTS: usize = 20;
const DT: f64 = 1e-3;

fn policy() -> Policy {
    // The paper's second simulation: e1 = 0.5 %, e2 = 10 %, c1 = 1.05, c2 = 0.77.
    Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 }
}

fn spline(dof: usize) -> PiecewisePath {
    let times: Vec<f64> = (0..WAYPOINTS).map(|i| i as f64 * 0.5).collect();
    let points: Vec<f64> = (0..WAYPOINTS * dof).map(|k| (k as f64 * 0.7).sin()).collect();
    PiecewisePath::spline(&times, &points, dof, Boundary::Clamped).unwrap()
}

/// The speed-aware policy aiming at the band between the paper's margins.
fn speed_aware() -> Policy {
    Policy::SpeedAware(SpeedAware { target: 5.0, speed_error: 0.5, memory: 1.0 })
}

fn tracker(dof: usize, t_check: f64, nearest: Option<NearestConfig>) -> TrackingScaler<PiecewisePath, JointSpace> {
    tracker_with(policy(), dof, t_check, nearest)
}

fn tracker_with(
    policy: Policy,
    dof: usize,
    t_check: f64,
    nearest: Option<NearestConfig>,
) -> TrackingScaler<PiecewisePath, JointSpace> {
    let path = spline(dof);
    let cfg = ScalerConfig::new(path.duration(), t_check, policy);
    let metric = ErrorMetric::new(JointSpace { dof }, 0.5).unwrap();
    TrackingScaler::new(path, TimeScaler::new(cfg).unwrap(), metric, nearest).unwrap()
}

/// A governed tracker: rate limits A = 2 /s, J = 20 /s², override 0.8, and joint velocity caps at
/// 60 % of each joint's peak speed on the path (so they bind), T_check = 0.05 s.
fn governed_tracker(dof: usize) -> TrackingScaler<PiecewisePath, JointSpace> {
    governed_tracker_with(dof, 0.05, None)
}

/// [`governed_tracker`] with check period `t_check` [s] and deadline `max_duration` [s].
fn governed_tracker_with(
    dof: usize,
    t_check: f64,
    max_duration: Option<f64>,
) -> TrackingScaler<PiecewisePath, JointSpace> {
    let path = spline(dof);
    let cfg = ScalerConfig { max_duration, ..ScalerConfig::new(path.duration(), t_check, policy()) };
    let scaler = TimeScaler::new(ScalerConfig {
        rate: RateMode::Governed(RateLimits { rate_accel: 2.0, rate_jerk: 20.0 }),
        ..cfg
    })
    .unwrap();
    let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut limits = vec![1e-6f64; dof];
    for k in 0..=2000 {
        path.eval(path.duration() * k as f64 / 2000.0, &mut q, &mut dq, &mut ddq);
        for (l, v) in limits.iter_mut().zip(&dq) {
            *l = l.max(0.6 * v.abs());
        }
    }
    let caps = SpeedCaps::joint_velocity(&path, &limits, 1000).unwrap();
    let metric = ErrorMetric::new(JointSpace { dof }, 0.5).unwrap();
    let mut tr = TrackingScaler::new(path, scaler, metric, None).unwrap();
    tr.set_caps(&caps).unwrap();
    tr.set_override(0.8).unwrap();
    tr
}

/// One scalar update on a 1 kHz clock with the paper's T_check = 0.05 s (a check every 50 ticks).
struct ScalarLoop {
    sc: TimeScaler,
    t: f64,
    i: usize,
}

impl ScalarLoop {
    fn new() -> Self {
        Self { sc: TimeScaler::new(ScalerConfig::new(10.0, 0.05, policy())).unwrap(), t: 0.0, i: 0 }
    }
    #[inline]
    fn step(&mut self) {
        self.i += 1;
        let e = if (self.i / 700).is_multiple_of(3) { 20.0 } else { 0.2 };
        black_box(self.sc.update(black_box(self.t), black_box(e)));
        self.t += DT;
    }
    fn restart_if_finished(&mut self) {
        if self.sc.finished() {
            self.sc.reset();
            self.t = 0.0;
        }
    }
}

/// One tracking update: measured q = last reference + a small offset (sometimes large).
struct TrackingLoop {
    tr: TrackingScaler<PiecewisePath, JointSpace>,
    out: Reference,
    q: Vec<f64>,
    t: f64,
    i: usize,
}

impl TrackingLoop {
    fn new(dof: usize) -> Self {
        Self::around(tracker(dof, 0.05, None))
    }
    /// A check at every tick (T_check below the tick) with `policy`.
    fn checking(policy: Policy, dof: usize) -> Self {
        Self::around(tracker_with(policy, dof, 1e-4, None))
    }
    fn governed(dof: usize) -> Self {
        Self::around(governed_tracker(dof))
    }
    fn around(tr: TrackingScaler<PiecewisePath, JointSpace>) -> Self {
        let dof = tr.path().dof();
        Self { tr, out: Reference::new(dof), q: vec![0.0; dof], t: 0.0, i: 0 }
    }
    #[inline]
    fn step(&mut self) {
        self.i += 1;
        let off = if (self.i / 700).is_multiple_of(3) { 0.1 } else { 0.001 };
        for (q, r) in self.q.iter_mut().zip(&self.out.q) {
            *q = r + off;
        }
        black_box(self.tr.update(black_box(self.t), &self.q, &mut self.out).unwrap());
        self.t += DT;
    }
    fn restart_if_finished(&mut self) {
        if self.tr.scaler().finished() {
            self.tr.reset();
            // The override is part of the operator's state: keep it across restarts.
            let _ = self.tr.set_override(0.8);
            self.t = 0.0;
        }
    }
}

/// Robot points near random path points, for the nearest-point check on a 10,000-sample grid.
struct NearestLoop {
    tr: TrackingScaler<PiecewisePath, JointSpace>,
    points: Vec<Vec<f64>>,
    i: usize,
}

impl NearestLoop {
    fn new(dof: usize) -> Self {
        let nearest = NearestConfig { back: 0.0, ahead: f64::INFINITY, samples: 10_000 };
        let tr = tracker(dof, 0.05, Some(nearest));
        let path = tr.path().clone();
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        let points = (0..1000)
            .map(|k| {
                let s = path.duration() * ((k as f64 * 0.618_033_988_75) % 1.0);
                path.eval(s, &mut q, &mut dq, &mut ddq);
                q.iter().enumerate().map(|(j, v)| v + 0.01 * ((k + j) as f64).cos()).collect()
            })
            .collect();
        Self { tr, points, i: 0 }
    }
    /// One check over the whole path (window [0, T]): the worst window for the search.
    #[inline]
    fn step(&mut self) -> Measurement {
        self.i = (self.i + 1) % self.points.len();
        self.tr.measure_point(black_box(0.0), &self.points[self.i]).unwrap()
    }
}

fn bench_scaler(c: &mut Criterion) {
    let mut l = ScalarLoop::new();
    c.bench_function("time_scaler/update", |b| {
        b.iter(|| {
            l.step();
            l.restart_if_finished();
        })
    });
}

fn bench_tracking(c: &mut Criterion) {
    for (group, make) in [
        ("tracking/update", TrackingLoop::new as fn(usize) -> TrackingLoop),
        ("tracking/update_governed", TrackingLoop::governed),
    ] {
        let mut g = c.benchmark_group(group);
        for dof in [2, 7] {
            let mut l = make(dof);
            g.bench_with_input(BenchmarkId::from_parameter(format!("{dof}_joints")), &dof, |b, _| {
                b.iter(|| {
                    l.step();
                    l.restart_if_finished();
                })
            });
        }
        g.finish();
    }
    // The policies side by side, with a check at every tick (the check's own cost shows).
    let mut g = c.benchmark_group("tracking/update_check_every_tick");
    for (name, policy) in [("semi_constant", policy()), ("speed_aware", speed_aware())] {
        for dof in [2, 7] {
            let mut l = TrackingLoop::checking(policy, dof);
            g.bench_with_input(BenchmarkId::new(name, format!("{dof}_joints")), &dof, |b, _| {
                b.iter(|| {
                    l.step();
                    l.restart_if_finished();
                })
            });
        }
    }
    g.finish();
}

fn bench_nearest(c: &mut Criterion) {
    let mut g = c.benchmark_group("nearest/check_10k_grid");
    for dof in [2, 7] {
        let mut l = NearestLoop::new(dof);
        g.bench_with_input(BenchmarkId::from_parameter(format!("{dof}_joints")), &dof, |b, _| {
            b.iter(|| black_box(l.step()))
        });
    }
    g.finish();
    // A tracking update that fires a nearest-point check at every tick (T_check below the tick).
    let mut g = c.benchmark_group("tracking/update_nearest_every_tick");
    for dof in [2, 7] {
        let nearest = NearestConfig { back: 0.0, ahead: f64::INFINITY, samples: 10_000 };
        let mut tr = tracker(dof, 1e-4, Some(nearest));
        let mut out = Reference::new(dof);
        let mut q = vec![0.0; dof];
        let mut t = 0.0;
        g.bench_with_input(BenchmarkId::from_parameter(format!("{dof}_joints")), &dof, |b, _| {
            b.iter(|| {
                for (qj, r) in q.iter_mut().zip(&out.q) {
                    *qj = r + 0.002;
                }
                black_box(tr.update(t, &q, &mut out).unwrap());
                t += DT;
                if tr.scaler().finished() {
                    tr.reset();
                    t = 0.0;
                }
            })
        });
    }
    g.finish();
}

/// Per-call statistics in nanoseconds.
struct Stats {
    mean: f64,
    p50: u64,
    p99: u64,
    p999: u64,
    max: u64,
}

fn stats(samples: &mut [u64]) -> Stats {
    let mean = samples.iter().sum::<u64>() as f64 / samples.len() as f64;
    samples.sort_unstable();
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
    Stats { mean, p50: at(0.5), p99: at(0.99), p999: at(0.999), max: samples[samples.len() - 1] }
}

/// Times `n` individual calls of `step` on `state`, with `between` run untimed after each.
fn time_calls<T>(n: usize, state: &mut T, mut step: impl FnMut(&mut T), mut between: impl FnMut(&mut T)) -> Stats {
    let mut samples = vec![0u64; n];
    // Warm up caches and branch predictors.
    for _ in 0..n / 10 {
        step(state);
        between(state);
    }
    for sample in samples.iter_mut() {
        let start = Instant::now();
        step(state);
        *sample = start.elapsed().as_nanos() as u64;
        between(state);
    }
    stats(&mut samples)
}

fn report(name: &str, n: usize, s: &Stats) {
    println!(
        "{name:<44} n = {n:>8}  mean {:>9.1} ns  p50 {:>7} ns  p99 {:>7} ns  p99.9 {:>7} ns  max {:>8} ns",
        s.mean, s.p50, s.p99, s.p999, s.max
    );
}

fn worst_cases() {
    println!("\nPer call, timed one by one with std::time::Instant (includes the timer overhead on the first line)");
    let n = 1_000_000;
    let s = time_calls(n, &mut (), |_| black_box(()), |_| {});
    report("timer overhead (empty call)", n, &s);
    let s = time_calls(n, &mut ScalarLoop::new(), ScalarLoop::step, ScalarLoop::restart_if_finished);
    report("time_scaler/update", n, &s);
    for dof in [2, 7] {
        let s = time_calls(n, &mut TrackingLoop::new(dof), TrackingLoop::step, TrackingLoop::restart_if_finished);
        report(&format!("tracking/update/{dof}_joints"), n, &s);
        let s = time_calls(n, &mut TrackingLoop::governed(dof), TrackingLoop::step, TrackingLoop::restart_if_finished);
        report(&format!("tracking/update_governed/{dof}_joints"), n, &s);
        for (name, policy) in [("semi_constant", policy()), ("speed_aware", speed_aware())] {
            let mut l = TrackingLoop::checking(policy, dof);
            let s = time_calls(n, &mut l, TrackingLoop::step, TrackingLoop::restart_if_finished);
            report(&format!("tracking/check_every_tick/{name}/{dof}_joints"), n, &s);
        }
    }
    let n = 100_000;
    for dof in [2, 7] {
        let s = time_calls(
            n,
            &mut NearestLoop::new(dof),
            |l| {
                black_box(l.step());
            },
            |_| {},
        );
        report(&format!("nearest/check_10k_grid/{dof}_joints"), n, &s);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    targets = bench_scaler, bench_tracking, bench_nearest
}

/// `TRAJSCALE_COUNT=LOOP/DOF/TICKS`: only that many ticks of a loop that checks at every tick,
/// for instruction counts under callgrind (run it with two tick counts; the difference over the
/// difference of ticks is the cost of one tick). `LOOP`: `semi_constant` or `speed_aware`
/// (`tracking/update_check_every_tick`), `governed` (the governed tracker), `governed_deadline`
/// (the same with a deadline of twice the path's duration, which the errors make the floor).
fn count_ticks(spec: &str) {
    let parts: Vec<&str> = spec.split('/').collect();
    let [name, dof, ticks] = parts[..] else { panic!("TRAJSCALE_COUNT must be LOOP/DOF/TICKS, got {spec:?}") };
    let (dof, ticks): (usize, usize) = (dof.parse().expect("DOF"), ticks.parse().expect("TICKS"));
    let deadline = 2.0 * spline(dof).duration();
    let mut l = match name {
        "semi_constant" => TrackingLoop::checking(policy(), dof),
        "speed_aware" => TrackingLoop::checking(speed_aware(), dof),
        "governed" => TrackingLoop::around(governed_tracker_with(dof, 1e-4, None)),
        "governed_deadline" => TrackingLoop::around(governed_tracker_with(dof, 1e-4, Some(deadline))),
        _ => panic!("LOOP must be semi_constant, speed_aware, governed or governed_deadline, got {name:?}"),
    };
    for _ in 0..ticks {
        l.step();
        l.restart_if_finished();
    }
}

fn main() {
    if let Ok(spec) = std::env::var("TRAJSCALE_COUNT") {
        return count_ticks(&spec);
    }
    benches();
    // `cargo bench` passes --bench; `cargo test --benches` does not (then one quick pass only).
    if std::env::args().any(|a| a == "--bench") {
        worst_cases();
    }
    Criterion::default().configure_from_args().final_summary();
}
