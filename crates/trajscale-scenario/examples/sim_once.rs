//! One run of the shipped paper_sim2 (`none`, `scaled` or `nearest`) through the scenario runner,
//! for profilers: docs/performance.md counts its instructions with
//! `valgrind --tool=callgrind target/release/examples/sim_once scaled`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn main() {
    let run = std::env::args().nth(1).unwrap_or_else(|| "scaled".into());
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/paper_sim2.toml");
    let scenario = trajscale_scenario::Scenario::load(&path).expect("the shipped scenario loads");
    let (trace, _) = scenario.simulate(&run, None, &AtomicBool::new(false)).expect("the paper's run simulates");
    println!("{run}: {} ticks", trace.len());
}
