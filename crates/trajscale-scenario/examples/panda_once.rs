//! One Panda circle run (for profiling): `cargo run --release -p trajscale-scenario --example panda_once`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/panda_circle.toml");
    let scenario = trajscale_scenario::Scenario::load(&path).expect("the shipped scenario loads");
    let start = std::time::Instant::now();
    let (trace, _) = scenario.simulate("semi_constant", None, &AtomicBool::new(false)).expect("it runs");
    let wall = start.elapsed().as_secs_f64();
    println!("{} ticks in {:.1} ms: {:.2} µs per tick", trace.len(), wall * 1e3, wall / trace.len() as f64 * 1e6);
}
