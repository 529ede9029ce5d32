//! `[robot] base, tip, locked` take a sub-chain of a URDF (the two-arm test robot's left arm) and
//! `plant.friction = "urdf"` reads the file's `<dynamics>`: the same run as the friction written
//! out by hand from the file, bit for bit. Bad chain options name their key.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use trajscale_scenario::Scenario;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf")
}

/// The left arm (5 coordinates: the elbow locked) from the torso to the left tool.
fn scenario(plant: &str) -> String {
    format!(
        r#"name = "left_arm"
[robot]
urdf = "dual_arm.urdf"
base = "torso"
tip = "left_tool"
locked = {{ left_elbow_joint = 0.4 }}
[path.waypoints]
times = [0.0, 1.0]
points = [[0.0, 0.1, 0.2, 0.1, 0.0], [0.4, -0.2, 0.5, 0.3, 0.6]]
boundary = "clamped"
[controller]
omega = 10.0
[error]
space = "tool"
unit = "mm"
{plant}
[[runs]]
name = "none"
timing = "none"
"#
    )
}

#[test]
fn a_locked_sub_chain_runs_with_the_urdfs_friction() {
    let parse = |text: &str| Scenario::parse(text, "left_arm.toml", &data()).unwrap();
    let from_file = parse(&scenario("[plant]\nfriction = \"urdf\""));
    // The file's <dynamics> of shoulder_pan, shoulder_lift, upper, forearm, wrist (read by eye).
    let by_hand =
        parse(&scenario("[plant.friction]\nviscous = [0.5, 0.0, 0.7, 0.9, 0.0]\ncoulomb = [0.0, 0.0, 0.4, 0.8, 0.0]"));
    let frictionless = parse(&scenario(""));
    let run = |s: &Scenario| s.simulate("none", None, &AtomicBool::new(false)).unwrap().0;
    let trace = run(&from_file);
    assert_eq!(trace.dof, 5);
    let q = trace.q;
    assert!(q.iter().all(|v| v.is_finite()));
    assert_eq!(q, run(&by_hand).q);
    assert_ne!(q, run(&frictionless).q);
}

/// The message of the error parsing or running `text` gives.
fn error(text: &str) -> String {
    match Scenario::parse(text, "left_arm.toml", &data()) {
        Err(e) => e.to_string(),
        Ok(s) => s.simulate("none", None, &AtomicBool::new(false)).map(|_| ()).unwrap_err().to_string(),
    }
}

#[test]
fn bad_chain_options_name_their_key() {
    let cases = [
        ("tip = \"left_tool\"", "tip = \"left_hand\"", "robot.tip", "no link `left_hand`"),
        ("base = \"torso\"", "base = \"right_mount\"", "robot.tip", "not below the base link"),
        ("left_elbow_joint = 0.4", "elbow = 0.4", "robot.locked", "no joint `elbow`"),
        ("left_elbow_joint = 0.4", "left_elbow_joint = 4.0", "robot.locked", "outside its limits"),
    ];
    for (from, to, key, needle) in cases {
        let err = error(&scenario("").replace(from, to));
        assert!(err.contains(key) && err.contains(needle), "{to}: {err}");
    }
    let err = error(&scenario("[plant]\nfriction = \"wet\""));
    assert!(err.contains("plant.friction") && err.contains("give a table or \"urdf\""), "{err}");
}
