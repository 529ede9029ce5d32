//! One Panda circle run (for profiling): `cargo run --release -p trajscale-scenario --example
//! panda_once [SUBSTEPS [INTEGRATOR [--against-rk4-64]]]`, the plant's `[sim] substeps` (default
//! `"auto"`) and `integrator` (default `"auto"`) set from the command line, as
//! `valgrind --tool=callgrind target/release/examples/panda_once 1 rk4` counts them. With
//! `--against-rk4-64` it also runs RK4 at 64 steps per period and prints the largest joint
//! position difference [rad] (the accuracy table of docs/performance.md).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// The `semi_constant` run with `[sim] substeps` and `integrator`: its joint positions
/// (tick-major) and the wall time of the simulation alone [s].
fn run(substeps: &str, integrator: &str) -> (Vec<f64>, usize, f64) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/panda_circle.toml");
    let text = std::fs::read_to_string(&path).expect("the shipped scenario reads");
    // panda_circle.toml has no [sim] table: one appended at the end sets the two keys.
    let text = format!("{text}\n[sim]\nsubsteps = {substeps}\nintegrator = {integrator:?}\n");
    let base = path.parent().expect("a folder").to_path_buf();
    let scenario =
        trajscale_scenario::Scenario::parse(&text, &path.display().to_string(), &base).expect("the scenario loads");
    let start = std::time::Instant::now();
    let (trace, _) = scenario.simulate("semi_constant", None, &AtomicBool::new(false)).expect("it runs");
    (trace.q.clone(), trace.len(), start.elapsed().as_secs_f64())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let substeps =
        args.get(1).map_or("\"auto\"".to_string(), |s| s.parse::<u32>().map_or(format!("{s:?}"), |k| k.to_string()));
    let integrator = args.get(2).cloned().unwrap_or_else(|| "auto".into());
    let (q, ticks, wall) = run(&substeps, &integrator);
    // The wall time includes loading the scenario and the inverse kinematics of its path.
    println!("{ticks} ticks in {:.1} ms: {:.2} µs per tick", wall * 1e3, wall / ticks as f64 * 1e6);
    if args.get(3).is_some_and(|a| a == "--against-rk4-64") {
        let (reference, ref_ticks, _) = run("64", "rk4");
        let gap = q.iter().zip(&reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!("max |Δq| against RK4 at 64 steps: {gap:.2e} rad ({ticks} and {ref_ticks} ticks)");
    }
}
