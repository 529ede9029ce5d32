//! Quick look at the paper's runs (development aid): prints travel time and largest error.
use trajscale::sim::{PaperRun, Timing};
use trajscale::{Mode, Policy, ScalerConfig};
fn main() {
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    for (name, t_check, initial, nearest) in [
        ("sim1 none", 0.0, false, false),
        ("sim1 scaled", 0.5, false, false),
        ("sim1 init", 0.5, true, false),
        ("sim2 scaled", 0.05, true, false),
        ("sim2 nearest", 0.05, true, true),
    ] {
        let timing = if t_check == 0.0 {
            Timing::Nominal
        } else {
            let mut cfg = ScalerConfig::new(2.0, t_check, policy);
            cfg.mode = Mode::Total;
            cfg.initial_check = initial;
            Timing::ErrorBased { scaler: cfg, nearest: nearest.then(Default::default) }
        };
        let start = std::time::Instant::now();
        let tr = PaperRun::new(timing).simulate().unwrap();
        let el = start.elapsed();
        println!("{name:14} ticks {} {:?} elapsed {:?}", tr.len(), tr.summary(1e-3), el);
    }
}
