//! The paper's scenario files give exactly the runs of the core's own description of the paper's
//! experiment (`PaperRun`): same traces, bit for bit.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use trajscale::presets::{PaperRun, Timing};
use trajscale::{Mode, NearestConfig, Policy, ScalerConfig};
use trajscale_scenario::Scenario;

fn shipped(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../python/trajscale/scenarios/{name}.toml"));
    Scenario::load(&path).unwrap()
}

fn scaled(t_check: f64, initial_check: bool) -> ScalerConfig {
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    ScalerConfig { mode: Mode::Total, initial_check, ..ScalerConfig::new(2.0, t_check, policy) }
}

#[test]
fn paper_scenarios_match_the_core_description_of_the_experiment() {
    let cancel = AtomicBool::new(false);
    let cases = [
        ("paper_sim1", "none", Timing::Nominal),
        ("paper_sim1", "scaled", Timing::ErrorBased { scaler: scaled(0.5, false), nearest: None }),
        ("paper_sim1", "scaled_initial_check", Timing::ErrorBased { scaler: scaled(0.5, true), nearest: None }),
        ("paper_sim2", "scaled", Timing::ErrorBased { scaler: scaled(0.05, true), nearest: None }),
        (
            "paper_sim2",
            "nearest",
            Timing::ErrorBased { scaler: scaled(0.05, true), nearest: Some(NearestConfig::default()) },
        ),
    ];
    for (scenario, run, timing) in cases {
        let (trace, metrics) = shipped(scenario).simulate(run, None, &cancel).unwrap();
        let mut reference = trajscale::Trace::default();
        PaperRun::new(timing).simulate_into(&mut reference, &|| false).unwrap();
        assert_same(&trace, &reference, &format!("{scenario}/{run}"));
        let summary = reference.summary(1e-3);
        assert_eq!(metrics.travel_time, summary.travel_time);
        assert_eq!(metrics, summary);
    }
}

#[test]
fn baselines_match_the_core_description() {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/paper_sim2.toml"),
    )
    .unwrap()
    .replace(
        "name = \"nearest\"\nlabel = \"with improved time scaling (nearest point)\"\ntiming = \"nearest\"",
        "name = \"h\"\ntiming = \"hollerbach\"\n[[runs]]\nname = \"tl\"\ntiming = \"torque_limited\"\nplant.payload.mass = 0.5",
    );
    let scenario = Scenario::parse(&text, "mem.toml", std::path::Path::new(".")).unwrap();
    let cancel = AtomicBool::new(false);
    let (h, _) = scenario.simulate("h", None, &cancel).unwrap();
    let paper = PaperRun::new(Timing::Nominal);
    let reference = PaperRun { timing: paper.hollerbach_timing().unwrap(), ..paper }.simulate().unwrap();
    assert_same(&h, &reference, "hollerbach");
    let (tl, _) = scenario.simulate("tl", None, &cancel).unwrap();
    let reference = PaperRun {
        payload: 0.5,
        ..PaperRun::new(Timing::TorqueLimited { margin: 0.05, gain: trajscale::source::DEFAULT_GAIN })
    }
    .simulate()
    .unwrap();
    assert_same(&tl, &reference, "torque_limited");
}

/// Equal to the bit, NaN included: the speed-aware estimate columns are NaN for the other policies,
/// and NaN != NaN under `PartialEq`. `{:?}` prints every f64 in its shortest round-trip form.
fn assert_same(trace: &trajscale::Trace, reference: &trajscale::Trace, what: &str) {
    assert!(format!("{trace:?}") == format!("{reference:?}"), "{what}: the traces differ");
}
