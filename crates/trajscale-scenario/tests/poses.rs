//! Pose paths and the pose error in scenarios: the shipped Panda circle holds its tool
//! orientation between the spline's knots, a polyline of poses and a CSV of poses run end to end
//! with the pose error, and bad orientation keys name their key.

use std::path::{Path as FsPath, PathBuf};
use std::sync::atomic::AtomicBool;

use trajscale::robot::multibody::rotation_angle;
use trajscale::{Multibody, Path};
use trajscale_scenario::Scenario;

const PANDA_CIRCLE: &str = include_str!("../../../python/trajscale/scenarios/panda_circle.toml");
const PANDA_URDF: &str = include_str!("../../../python/trajscale/data/robots/panda.urdf");

/// A UR5 polyline of poses: the tool turns by 30° between the points (shared with the
/// Python pose test).
const UR5_POSES: &str = include_str!("../../../tests/data/ur5_poses.toml");

fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("trajscale-scenario-poses-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn load(tag: &str, text: &str, files: &[(&str, &str)]) -> trajscale_scenario::Result<Scenario> {
    let dir = folder(tag);
    for (name, content) in files {
        std::fs::write(dir.join(name), content).unwrap();
    }
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    Scenario::load(&file)
}

/// Builds every run; the error's key and message.
fn error_of(tag: &str, text: &str, files: &[(&str, &str)]) -> (String, String) {
    let err = load(tag, text, files)
        .and_then(|s| {
            for run in &s.runs {
                s.prepare(run, run.settings.clone(), None)?;
            }
            Ok(())
        })
        .expect_err(tag);
    assert!(!err.to_string().contains('\n'), "{tag}: {err}");
    (err.key, err.message)
}

fn minimum_jerk(tau: f64) -> f64 {
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// The shipped Panda circle's joint path, evaluated between its knots (every 0.5 ms, 15 per
/// knot interval): the tool on the analytic circle to 1e-9 m and at the seed's orientation to
/// 1e-6 rad.
#[test]
fn the_panda_circle_keeps_its_tool_orientation_between_knots() {
    let scenario = Scenario::parse(PANDA_CIRCLE, "panda_circle.toml", FsPath::new(".")).unwrap();
    let run = scenario.find("none").unwrap();
    let prepared = scenario.prepare(run, run.settings.clone(), None).unwrap();
    let path = prepared.path();
    let model = Multibody::from_urdf_str(PANDA_URDF).unwrap();
    let tool = model.frame("panda_hand_tcp").unwrap();
    let seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let held = model.frame_pose(&seed, tool, [0.0; 3]).rotation;
    let (mut q, mut dq, mut ddq) = ([0.0; 7], [0.0; 7], [0.0; 7]);
    let (mut worst_angle, mut worst_distance) = (0.0f64, 0.0f64);
    for i in 0..=6000 {
        let t = 3.0 * i as f64 / 6000.0;
        path.eval(t, &mut q, &mut dq, &mut ddq);
        let pose = model.frame_pose(&q, tool, [0.0; 3]);
        worst_angle = worst_angle.max(rotation_angle(&pose.rotation, &held));
        let (s, c) = (std::f64::consts::TAU * minimum_jerk(t / 3.0)).sin_cos();
        let on_circle = [0.5 + 0.05 * c, 0.05 * s, 0.3];
        worst_distance = worst_distance.max(trajscale::distance(&pose.position, &on_circle));
    }
    assert!(worst_angle < 1e-6, "the tool turns by {worst_angle:e} rad");
    assert!(worst_distance < 1e-9, "the tool leaves the circle by {worst_distance:e} m");
}

/// A polyline of poses with the pose error, end to end: the reference reaches every pose, and
/// the error-based run finishes with the pose error finite and small.
#[test]
fn a_pose_path_runs_end_to_end_with_the_pose_error() {
    let scenario = load("ur5", UR5_POSES, &[]).unwrap();
    for name in ["none", "error"] {
        let (trace, metrics) = scenario.simulate(name, None, &AtomicBool::new(false)).unwrap();
        assert!(metrics.finished, "{name}: {metrics:?}");
        // The trace's points are the tool's; the pose error is at least their distance [mm] and,
        // with the orientation's part, more somewhere.
        let points = trace.p.chunks_exact(3).zip(trace.p_ref.chunks_exact(3)).zip(&trace.error);
        let extra = points.map(|((p, r), e)| e - 1000.0 * trajscale::distance(p, r)).collect::<Vec<_>>();
        assert!(extra.iter().all(|x| *x > -1e-9), "{name}");
        assert!(extra.iter().any(|x| *x > 1e-3), "{name}: the orientation adds nothing");
        assert!(trace.error.iter().all(|e| e.is_finite()), "{name}");
        assert!(metrics.max_error > 0.0 && metrics.max_error < 20.0, "{name}: {metrics:?}");
    }
    let run = scenario.find("none").unwrap();
    let prepared = scenario.prepare(run, run.settings.clone(), None).unwrap();
    let model = Multibody::from_urdf_str(include_str!("../../../python/trajscale/data/robots/ur5.urdf")).unwrap();
    let tool = model.frame("tool0").unwrap();
    let mut q = [0.0; 6];
    let (mut dq, mut ddq) = ([0.0; 6], [0.0; 6]);
    // The segments share the 2 s in proportion to their lengths: the middle point's time.
    let (a, b) = (0.11f64.hypot(0.05), 0.05f64.hypot(0.05));
    prepared.path().eval(2.0 * a / (a + b), &mut q, &mut dq, &mut ddq);
    let middle = model.frame_pose(&q, tool, [0.0; 3]);
    assert!(trajscale::distance(&middle.position, &[0.45, 0.0, 0.4]) < 1e-9);
    let turned = trajscale::robot::multibody::rotation_from_quaternion("q", [0.9659258, 0.258819, 0.0, 0.0]).unwrap();
    assert!(rotation_angle(&middle.rotation, &turned) < 1e-6);
}

#[test]
fn a_csv_of_poses_is_a_path() {
    let text = UR5_POSES
        .replace("points = [[0.45, 0.11, 0.45], [0.45, 0.0, 0.4], [0.4, 0.0, 0.45]]\n", "file = \"poses.csv\"\n")
        .replace("quaternions = [[1.0, 0.0, 0.0, 0.0], [0.9659258, 0.258819, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]\n", "");
    let rows: String = (0..=40)
        .map(|i| {
            let t = i as f64 / 40.0;
            format!("{t},0.45,{},0.45,1,0,0,0\n", 0.11 - 0.05 * minimum_jerk(t))
        })
        .collect();
    let scenario = load("csv", &text, &[("poses.csv", &format!("t,x,y,z,qx,qy,qz,qw\n{rows}"))]).unwrap();
    let (_, metrics) = scenario.simulate("error", None, &AtomicBool::new(false)).unwrap();
    assert!(metrics.finished && metrics.max_error < 20.0, "{metrics:?}");
    let (key, message) =
        error_of("csv_bad", &text, &[("poses.csv", "0,0.45,0.11,0.45,1,0,0,0\n1,0.45,0.1,0.45,0,0,0\n")]);
    assert_eq!(key, "path.cartesian.file");
    assert!(message.contains("row 2") && message.contains("8"), "{message}");
}

#[test]
fn bad_orientation_keys_name_their_key() {
    let quaternions = "quaternions = [[1.0, 0.0, 0.0, 0.0], [0.9659258, 0.258819, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]";
    let cases = [
        ("q_len", UR5_POSES.replace(quaternions, "quaternions = [[1.0, 0.0, 0.0, 0.0]]"), "path.cartesian.quaternions"),
        (
            "q_zero",
            UR5_POSES.replace("[1.0, 0.0, 0.0, 0.0]]", "[0.0, 0.0, 0.0, 0.0]]"),
            "path.cartesian.quaternions[2]",
        ),
        ("turning", UR5_POSES.replace(quaternions, "orientation = \"turning\""), "path.cartesian.orientation"),
        ("both", UR5_POSES.replace(quaternions, "quaternion = [1, 0, 0, 0]\nrpy = [0, 0, 0]"), "path.cartesian.rpy"),
        ("no_angle_scale", UR5_POSES.replace("angle_scale = 1.0\n", ""), "error.angle_scale"),
        (
            "combine",
            UR5_POSES.replace("angle_scale = 1.0\n", "angle_scale = 1.0\ncombine = \"sum\"\n"),
            "error.combine",
        ),
        ("deg", UR5_POSES.replace("unit = \"mm\"", "unit = \"deg\""), "error.unit"),
        // The middle point out of reach.
        ("far", UR5_POSES.replace("[0.45, 0.0, 0.4]", "[1.45, 0.0, 0.4]"), "path.cartesian"),
    ];
    for (tag, text, key) in cases {
        let (got, message) = error_of(tag, &text, &[]);
        assert_eq!(got, key, "{tag}: {message}");
    }
    let (_, message) = error_of("far2", &UR5_POSES.replace("[0.45, 0.0, 0.4]", "[1.45, 0.0, 0.4]"), &[]);
    assert!(message.contains("point ") && message.contains("out of reach"), "{message}");
}
