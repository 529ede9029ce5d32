//! One run of paper_sim2 (`none`, `scaled` or `nearest`), for profilers: the README counts its
//! instructions with `valgrind --tool=callgrind target/release/examples/sim_once scaled`.
use trajscale::{PaperRun, Policy, ScalerConfig, Timing};
fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "scaled".into());
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    let mut cfg = ScalerConfig::new(2.0, 0.05, policy);
    cfg.initial_check = true;
    let timing = match which.as_str() {
        "none" => Timing::Nominal,
        "nearest" => Timing::ErrorBased { scaler: cfg, nearest: Some(Default::default()) },
        _ => Timing::ErrorBased { scaler: cfg, nearest: None },
    };
    let trace = PaperRun::new(timing).simulate().expect("the paper's run is valid");
    println!("{which}: {} ticks", trace.len());
}
