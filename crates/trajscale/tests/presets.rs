//! The paper's preset: its runs with both baselines (Hollerbach's uniform rate from the nominal
//! model only, the torque-limited source finishing), and bad settings named.

use trajscale::{PaperRun, Path, Timing};

#[test]
fn paper_runs_with_both_baselines() {
    let mut run = PaperRun::new(Timing::Nominal);
    let Timing::Offline(retimed) = run.hollerbach_timing().unwrap() else { panic!("an offline timing") };
    let c = run.task.duration / retimed.duration();
    assert!(c > 1.0 && c < 2.0, "c = {c}");
    run.timing = Timing::Offline(retimed.clone());
    let summary = run.simulate().unwrap().summary(run.dt);
    assert!(summary.finished && (summary.travel_time - retimed.duration()).abs() < 1.5e-3, "{summary:?}");
    println!("paper, hollerbach: c = {c:.9}, T = {:.6} s, {summary:?}", retimed.duration());
    // The rate is the nominal model's: the plant's friction, payload and limit scale do not enter.
    let other = PaperRun { payload: 2.0, limit_scale: 0.5, friction: [1.0, 3.0], ..run.clone() };
    assert_eq!(other.hollerbach_timing().unwrap(), run.hollerbach_timing().unwrap());

    let run = PaperRun::new(Timing::TorqueLimited { margin: 0.05, gain: 10.0 });
    let summary = run.simulate().unwrap().summary(run.dt);
    assert!(summary.finished, "{summary:?}");
    println!("paper, torque_limited (margin 0.05): {summary:?}");
    let bad = PaperRun::new(Timing::TorqueLimited { margin: 1.0, gain: 10.0 });
    assert_eq!(bad.simulate().unwrap_err().field(), "margin");
}
