//! The shipped paper scenarios through the scenario runner, against what does not depend on it:
//! the spec's geometry of the task (Section V: centre (0.18, 0.75) m, R = 0.08 m, one revolution
//! from −π/2 in 2 s, the robot at rest 3 cm outside the circle at −π/4), Hollerbach's definition
//! of the uniform rate (the largest one whose nominal torques stay within the nominal limits,
//! whatever the plant), and the torque-limited source never running ahead of the nominal timing.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use trajscale::{inverse_dynamics, Path, PositioningTool, Trace};
use trajscale_scenario::{Metrics, Scenario};

/// The spec's numbers (docs/positioning-tool.md), written here, not read from the code.
const CENTRE: [f64; 2] = [0.18, 0.75];
const RADIUS: f64 = 0.08;
const DURATION: f64 = 2.0;
const START_OFFSET: f64 = 0.03;
const LIMITS: [f64; 2] = [250.0, 12.0];
const DT: f64 = 1e-3;

fn text(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../python/trajscale/scenarios/{name}.toml"));
    std::fs::read_to_string(path).unwrap()
}

fn simulate(scenario: &Scenario, run: &str) -> (Trace, Metrics) {
    scenario.simulate(run, None, &AtomicBool::new(false)).unwrap()
}

fn point(trace: &Trace, column: &[f64], k: usize) -> [f64; 2] {
    [column[k * trace.dim], column[k * trace.dim + 1]]
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn the_nominal_run_follows_the_specs_circle_from_the_specs_start() {
    let scenario = Scenario::parse(&text("paper_sim1"), "paper_sim1.toml", std::path::Path::new(".")).unwrap();
    let (trace, metrics) = simulate(&scenario, "none");
    assert_eq!(trace.dim, 2);
    // The reference is on the circle at every tick, from −π/2 back to −π/2 after one revolution.
    for k in 0..trace.len() {
        let r = distance(point(&trace, &trace.p_ref, k), CENTRE);
        assert!((r - RADIUS).abs() < 1e-6 * RADIUS, "reference at {} m from the centre at tick {k}", r);
    }
    let first = [CENTRE[0] + RADIUS * (-FRAC_PI_2).cos(), CENTRE[1] + RADIUS * (-FRAC_PI_2).sin()];
    assert!(distance(point(&trace, &trace.p_ref, 0), first) < 1e-9);
    assert!(distance(point(&trace, &trace.p_ref, trace.len() - 1), first) < 1e-9);
    // The robot starts at rest 3 cm outside the circle at −π/4; the error is the distance in % of R.
    let r0 = RADIUS + START_OFFSET;
    let start = [CENTRE[0] + r0 * (-FRAC_PI_4).cos(), CENTRE[1] + r0 * (-FRAC_PI_4).sin()];
    assert!(distance(point(&trace, &trace.p, 0), start) < 1e-9);
    let expected = 100.0 * distance(start, first) / RADIUS;
    assert!((trace.error[0] - expected).abs() < 1e-6, "{} vs {expected}", trace.error[0]);
    // Unscaled, the motion takes the task's 2 s (to the tick).
    assert!(metrics.finished && (metrics.travel_time - DURATION).abs() <= DT, "{metrics:?}");
}

/// paper_sim2 with runs of the two baselines: Hollerbach's on the spec's plant and on a plant
/// that differs in every unknown, and the torque-limited source.
fn baselines() -> Scenario {
    let text = text("paper_sim2").replace(
        "name = \"nearest\"\nlabel = \"with improved time scaling (nearest point)\"\ntiming = \"nearest\"",
        "name = \"h\"\ntiming = \"hollerbach\"\n\
         [[runs]]\nname = \"h_other_plant\"\ntiming = \"hollerbach\"\n\
         plant = { limit_scale = 0.5, payload = { mass = 2.0 }, friction = { viscous = [1.0, 3.0] } }\n\
         [[runs]]\nname = \"tl\"\ntiming = \"torque_limited\"\nplant.payload.mass = 0.5",
    );
    Scenario::parse(&text, "mem.toml", std::path::Path::new(".")).unwrap()
}

#[test]
fn hollerbachs_rate_is_the_largest_the_nominal_torque_limits_allow() {
    let scenario = baselines();
    let (trace, metrics) = simulate(&scenario, "h");
    let planned = trace.travel_time[0];
    assert!(trace.travel_time.iter().all(|t| *t == planned), "an offline timing does not change");
    assert!(metrics.finished && (metrics.travel_time - planned).abs() <= DT, "{metrics:?} vs {planned}");
    let c = DURATION / planned;
    assert!(c > 1.0 && c < 2.0, "c = {c}");
    // The nominal model's torques along θ(c·t) at the sampled points touch a nominal limit and
    // exceed none: τ = ID(θ, c·θ', c²·θ'').
    let run = scenario.find("h").unwrap();
    let prepared = scenario.prepare(run, run.settings.clone(), None).unwrap();
    let path = prepared.path();
    let samples = (path.knots().len() - 1) * 10 + 1;
    let (mut q, mut dq, mut ddq, mut tau) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    let mut worst = 0.0f64;
    for k in 0..samples {
        path.eval(DURATION * k as f64 / (samples - 1) as f64, &mut q, &mut dq, &mut ddq);
        let (dq, ddq) = (dq.map(|v| c * v), ddq.map(|v| c * c * v));
        inverse_dynamics(&PositioningTool::nominal(), &q, &dq, &ddq, &mut tau).unwrap();
        worst = worst.max(tau.iter().zip(LIMITS).map(|(t, l)| t.abs() / l).fold(0.0, f64::max));
    }
    assert!((worst - 1.0).abs() < 1e-9, "largest torque / limit = {worst}");
    // The plant (payload, friction, real limits) does not enter: the controller plans on its model.
    let (other, _) = simulate(&scenario, "h_other_plant");
    assert_eq!(other.travel_time[0], planned);
}

#[test]
fn the_torque_limited_source_finishes_and_never_runs_ahead_of_the_nominal_timing() {
    let (trace, metrics) = simulate(&baselines(), "tl");
    assert!(metrics.finished, "{metrics:?}");
    assert!(trace.rate.iter().all(|r| (0.0..=1.0).contains(r)), "a rate outside [0, 1]");
    assert!(metrics.travel_time >= DURATION - DT, "{metrics:?}");
}
