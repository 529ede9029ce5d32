//! Closed-loop simulation speed: the shipped paper_sim2's three runs (`none`, `scaled`, `nearest`)
//! through the scenario runner ([`Prepared::simulate_into`], the trace's buffers reused), as
//! `cargo bench -p trajscale-scenario --bench simulation`. Besides criterion's report, prints per
//! run the simulated time (ticks × control period) over the mean wall time of every iteration
//! timed: "× real time".

use std::cell::Cell;
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use trajscale::Trace;
use trajscale_scenario::{Prepared, Scenario};

/// paper_sim2's run `name`, prepared once (its path built, its scenario checked).
fn prepared(scenario: &Scenario, name: &str) -> Prepared {
    let run = scenario.find(name).expect("a shipped run");
    scenario.prepare(run, run.settings.clone(), None).expect("the shipped run prepares")
}

fn bench_paper_sim2(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/paper_sim2.toml");
    let scenario = Scenario::load(&path).expect("the shipped scenario loads");
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("paper_sim2");
    group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    let mut report = Vec::new();
    for name in ["none", "scaled", "nearest"] {
        let run = prepared(&scenario, name);
        let mut trace = Trace::default();
        run.simulate_into(&mut trace, &cancel).expect("the paper's run simulates");
        let simulated = trace.len() as f64 * run.settings.sim.dt;
        let (total, iters) = (Cell::new(Duration::ZERO), Cell::new(0u64));
        group.bench_function(name, |b| {
            b.iter_custom(|n| {
                let start = Instant::now();
                for _ in 0..n {
                    run.simulate_into(black_box(&mut trace), &cancel).expect("the paper's run simulates");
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
