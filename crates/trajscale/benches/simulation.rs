//! Closed-loop simulation speed: paper_sim2's three runs (`none`, `scaled`, `nearest`) through
//! [`PaperRun::simulate_into`] with the trace's buffers reused, as `cargo bench -p trajscale
//! --bench simulation`. Besides criterion's report, prints per run the simulated time
//! (ticks × control period) over the mean wall time of every iteration timed: "× real time".

use std::cell::Cell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use trajscale::{Mode, NearestConfig, PaperRun, Policy, ScalerConfig, Timing, Trace};

/// paper_sim2's scaler: `T_check = 0.05 s`, semi-constant (0.5 %, 10 %, 1.05, 0.77), total
/// mode, initial check.
fn sim2_scaler() -> ScalerConfig {
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    ScalerConfig { mode: Mode::Total, initial_check: true, ..ScalerConfig::new(2.0, 0.05, policy) }
}

fn runs() -> [(&'static str, PaperRun); 3] {
    [
        ("none", PaperRun::new(Timing::Nominal)),
        ("scaled", PaperRun::new(Timing::ErrorBased { scaler: sim2_scaler(), nearest: None })),
        (
            "nearest",
            PaperRun::new(Timing::ErrorBased { scaler: sim2_scaler(), nearest: Some(NearestConfig::default()) }),
        ),
    ]
}

fn bench_paper_sim2(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper_sim2");
    group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    let mut report = Vec::new();
    for (name, run) in runs() {
        let mut trace = Trace::default();
        run.simulate_into(&mut trace, &|| false).expect("the paper's run simulates");
        let simulated = trace.len() as f64 * run.dt;
        let (total, iters) = (Cell::new(Duration::ZERO), Cell::new(0u64));
        group.bench_function(name, |b| {
            b.iter_custom(|n| {
                let start = Instant::now();
                for _ in 0..n {
                    run.simulate_into(black_box(&mut trace), &|| false).expect("the paper's run simulates");
                }
                let elapsed = start.elapsed();
                total.set(total.get() + elapsed);
                iters.set(iters.get() + n);
                elapsed
            })
        });
        let mean = total.get().as_secs_f64() / iters.get() as f64;
        report.push((name, trace.len(), simulated, mean));
    }
    group.finish();
    println!("\npaper_sim2, × real time (simulated time / mean wall time of all timed iterations):");
    for (name, ticks, simulated, mean) in report {
        println!(
            "  {name:<8} {ticks:>5} ticks, {simulated:.3} s simulated, {:.3} ms per run, {:.3} µs per tick → {:.0} × real time",
            mean * 1e3,
            mean / ticks as f64 * 1e6,
            simulated / mean
        );
    }
}

criterion_group!(benches, bench_paper_sim2);
criterion_main!(benches);
