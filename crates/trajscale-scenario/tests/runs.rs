//! Runs on a URDF robot under each controller law of `[controller]`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use trajscale_scenario::Scenario;

#[test]
fn every_controller_law_follows_the_ur5_waypoints() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/trajscale/scenarios/ur5_pick_place.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut rms = Vec::new();
    for kind in ["computed_torque", "pd_gravity", "independent_pid"] {
        let text = text.replace("omega = 10.0", &format!("omega = 10.0\nkind = \"{kind}\""));
        let scenario = Scenario::parse(&text, "ur5.toml", path.parent().unwrap()).unwrap();
        let (trace, metrics) = scenario.simulate("none", None, &AtomicBool::new(false)).unwrap();
        assert!(metrics.finished && trace.tau.iter().all(|v| v.is_finite()), "{kind}");
        assert!(metrics.max_error < 100.0, "{kind}: {metrics:?}"); // [mm]
        rms.push(metrics.rms_error);
    }
    // The model-based law tracks best: the others know the model only through one inertia per joint.
    assert!(rms[0] < rms[1] && rms[0] < rms[2], "{rms:?}");
}
