//! Development aid: wall time of the paper's sim2 runs, repeated (for profiling).
use trajscale::sim::{PaperRun, Timing, Trace};
use trajscale::{Policy, ScalerConfig};
fn main() {
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    let mut cfg = ScalerConfig::new(2.0, 0.05, policy);
    cfg.initial_check = true;
    let runs = [
        ("none", Timing::Nominal),
        ("scaled", Timing::ErrorBased { scaler: cfg, nearest: None }),
        ("nearest", Timing::ErrorBased { scaler: cfg, nearest: Some(Default::default()) }),
    ];
    let mut trace = Trace::default();
    for (name, timing) in runs {
        let run = PaperRun::new(timing);
        let n = 50;
        let start = std::time::Instant::now();
        for _ in 0..n {
            run.simulate_into(&mut trace).unwrap();
        }
        let el = start.elapsed().as_secs_f64() / n as f64;
        let simulated = trace.t[trace.len() - 1];
        println!(
            "{name:8} {:.3} ms per run, {:.0} x real time, {:.0} ns/tick",
            el * 1e3,
            simulated / el,
            el / trace.len() as f64 * 1e9
        );
    }
}
