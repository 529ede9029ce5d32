//! One Panda circle run (for profiling): `cargo run --release -p trajscale-scenario --example
//! panda_once [SUBSTEPS [INTEGRATOR]]`, the plant's `[sim] substeps` (default `"auto"`) and
//! `integrator` (default `"rk4"`) set from the command line, as
//! `valgrind --tool=callgrind target/release/examples/panda_once 1 rk4` counts them.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/panda_circle.toml");
    let substeps = std::env::args().nth(1).map_or("\"auto\"".to_string(), |s| s.parse::<u32>().map_or(format!("{s:?}"), |k| k.to_string()));
    let integrator = std::env::args().nth(2).unwrap_or_else(|| "rk4".into());
    let text = std::fs::read_to_string(&path).expect("the shipped scenario reads");
    // panda_circle.toml has no [sim] table: one appended at the end sets the two keys.
    let text = format!("{text}\n[sim]\nsubsteps = {substeps}\nintegrator = {integrator:?}\n");
    let base = path.parent().expect("a folder").to_path_buf();
    let scenario = trajscale_scenario::Scenario::parse(&text, &path.display().to_string(), &base).expect("the scenario loads");
    let start = std::time::Instant::now();
    let (trace, _) = scenario.simulate("semi_constant", None, &AtomicBool::new(false)).expect("it runs");
    let wall = start.elapsed().as_secs_f64();
    println!("{} ticks in {:.1} ms: {:.2} µs per tick", trace.len(), wall * 1e3, wall / trace.len() as f64 * 1e6);
}
