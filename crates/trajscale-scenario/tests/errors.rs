//! A table of bad scenario files: each gives one error naming the file and the key (or the CSV
//! row), never a panic.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use trajscale_scenario::Scenario;

const GOOD: &str = r#"
name = "demo"
[robot]
name = "positioning_tool"
[path.paper_circle]
[scaler]
t_check = 0.1
[[runs]]
name = "a"
timing = "error"
"#;

const WAYPOINTS: &str = r#"
name = "wp"
[robot]
name = "positioning_tool"
[path.csv]
file = "path.csv"
[error]
space = "joint"
unit = "percent"
scale = 0.1
[[runs]]
name = "a"
timing = "none"
"#;

fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("trajscale-scenario-errors-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Loads (and builds every run of) `text` written to a file; the error's key and message.
fn error_of(tag: &str, text: &str, csv: Option<&str>) -> (String, String, String) {
    let dir = folder(tag);
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).unwrap();
    if let Some(csv) = csv {
        std::fs::write(dir.join("path.csv"), csv).unwrap();
    }
    let result = Scenario::load(&file).and_then(|s| {
        for run in &s.runs {
            s.prepare(run, run.settings.clone(), None)?;
        }
        Ok(())
    });
    let err = result.expect_err(tag);
    let line = err.to_string();
    assert!(line.starts_with(&file.display().to_string()), "{tag}: {line}");
    assert!(!line.contains('\n'), "{tag}: one line, got {line:?}");
    (err.key, err.message, line)
}

#[test]
fn each_bad_file_names_its_key() {
    let cases: &[(&str, String, &str, &str)] = &[
        ("unknown_key", GOOD.replace("t_check = 0.1", "t_check = 0.1\ncolour = 3"), "scaler.colour", "not a known key"),
        ("unknown_table", format!("{GOOD}\n[extra]\n"), "extra", "not a known key"),
        ("unknown_run_key", format!("{GOOD}colour = 3\n"), "runs[0].colour", "not a known key"),
        ("wrong_type", GOOD.replace("t_check = 0.1", "t_check = \"fast\""), "scaler.t_check", "invalid type"),
        ("negative", GOOD.replace("t_check = 0.1", "t_check = -1.0"), "scaler.t_check", "> 0"),
        ("payload", format!("{GOOD}plant.payload.mass = -1\n"), "runs[0].plant.payload.mass", "must be >= 0"),
        ("noise_inf", format!("{GOOD}plant.sensor.noise_std = inf\n"), "runs[0].plant.sensor.noise_std", "finite"),
        ("noise_neg", format!("{GOOD}plant.sensor.noise_std = -1\n"), "runs[0].plant.sensor.noise_std", ">= 0"),
        (
            "dropout_nan",
            format!("{GOOD}plant.sensor.dropout = [nan, 1.0]\n"),
            "runs[0].plant.sensor.dropout[0]",
            "finite",
        ),
        ("cross_field", format!("{GOOD}scaler.policy.e1 = 20.0\n"), "scaler.policy.e2", "must be > e1 = 20"),
        ("run_cross_field", format!("{GOOD}scaler.policy.e2 = 0.1\n"), "runs[0].scaler.policy.e2", "must be > e1"),
        ("policy_key", format!("{GOOD}scaler.policy.e_ok = 1.0\n"), "runs[0].scaler.policy.e_ok", "not a known key"),
        (
            "policy_kind",
            format!("{GOOD}scaler.policy.kind = \"fast\"\n"),
            "runs[0].scaler.policy.kind",
            "unknown variant",
        ),
        ("rate_jerk", format!("{GOOD}scaler.rate_accel = 2.0\n"), "runs[0].scaler", "rate_jerk"),
        ("deadline", format!("{GOOD}scaler.max_duration = 0.1\n"), "runs[0].scaler.max_duration", "shorter than"),
        ("timing", GOOD.replace("timing = \"error\"", "timing = \"magic\""), "runs[0].timing", "must be one of"),
        ("no_timing", GOOD.replace("timing = \"error\"", ""), "runs[0].timing", "is missing"),
        ("no_name", GOOD.replace("name = \"demo\"", ""), "name", "is missing"),
        ("no_runs", GOOD.split("[[runs]]").next().unwrap().to_string(), "runs", "at least one run"),
        ("repeated", format!("{GOOD}[[runs]]\nname = \"a\"\ntiming = \"none\"\n"), "runs[1].name", "repeats"),
        ("file_name", GOOD.replace("name = \"a\"", "name = \"../a\""), "runs[0].name", "letters"),
        ("no_robot", GOOD.replace("[robot]\nname = \"positioning_tool\"", ""), "robot", "is missing"),
        ("robot_name", GOOD.replace("positioning_tool", "r2d2"), "robot.name", "not a shipped robot"),
        (
            "two_paths",
            format!("{GOOD}path.waypoints.times = [0, 1]\npath.waypoints.points = [[0, 0], [0, 1]]\n"),
            "runs[0].path",
            "exactly one",
        ),
        ("friction_len", format!("{GOOD}plant.friction.viscous = [1.0]\n"), "plant.friction.viscous", "2 joints"),
        ("dt", GOOD.replace("[scaler]", "[sim]\ndt = 0\n[scaler]"), "sim.dt", "must be in (0, 0.1]"),
        (
            "min_rate",
            GOOD.replace("t_check = 0.1", "t_check = 0.1\nmin_rate = 1e-300"),
            "scaler.min_rate",
            "could last",
        ),
        ("max_time", GOOD.replace("[scaler]", "[sim]\nmax_time = 1e9\n[scaler]"), "sim.max_time", "could last"),
        ("toml", "name = 'x'\nruns = [".into(), "", "line 2"),
        ("unit", GOOD.replace("[scaler]", "[error]\nunit = \"mm\"\nspace = \"joint\"\n[scaler]"), "error.unit", "mm"),
    ];
    for (tag, text, key, message) in cases {
        let (got_key, got_message, line) = error_of(tag, text, None);
        assert_eq!(&got_key, key, "{tag}: {line}");
        assert!(got_message.contains(message), "{tag}: {line}");
    }
}

#[test]
fn bad_csv_paths_name_the_row() {
    let cases = [
        ("csv_order", "t,q1,q2\n0,0,0\n0.5,0.1,0.1\n0.4,0.2,0.2\n", "row 4", "not after"),
        ("csv_nan", "t,q1,q2\n0,0,0\n0.5,nan,0.1\n1,0.2,0.2\n", "row 3", "not a finite number"),
        ("csv_text", "0,0,0\n0.5,x,0.1\n1,0.2,0.2\n", "row 2", "is not a number"),
        ("csv_width", "0,0,0\n0.5,0.1\n", "row 2", "expected the time then 2 positions"),
        ("csv_short", "t,q1,q2\n0,0,0\n", "", "at least 2 rows"),
    ];
    for (tag, csv, row, message) in cases {
        let (key, got, line) = error_of(tag, WAYPOINTS, Some(csv));
        assert_eq!(key, "path.csv.file", "{tag}: {line}");
        assert!(got.contains("path.csv") && got.contains(row) && got.contains(message), "{tag}: {line}");
    }
    let (key, got, _) = error_of("csv_missing", &WAYPOINTS.replace("\"path.csv\"", "\"nothing.csv\""), None);
    assert_eq!(key, "path.csv.file");
    assert!(got.contains("nothing.csv: cannot be read: no such file"), "{got}");
}

#[test]
fn a_csv_path_is_followed_as_sampled() {
    // Positions of a quintic q(s) = s³(10 − 15s + 6s²) on [0, 1] with exact velocities and
    // accelerations: the path read back is that polynomial between the samples too.
    let rows: String = (0..=20)
        .map(|i| {
            let s = i as f64 / 20.0;
            let (q, dq, ddq) = quintic(s);
            format!("{s},{q},{},{dq},{},{ddq},{}\n", -q, -dq, -ddq)
        })
        .collect();
    let dir = folder("csv_good");
    std::fs::write(dir.join("path.csv"), format!("time,a,b,da,db,dda,ddb\n{rows}")).unwrap();
    std::fs::write(dir.join("ok.toml"), WAYPOINTS).unwrap();
    let scenario = Scenario::load(&dir.join("ok.toml")).unwrap();
    let run = &scenario.runs[0];
    let prepared = scenario.prepare(run, run.settings.clone(), None).unwrap();
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    use trajscale::Path;
    for s in [0.013, 0.37, 0.911] {
        prepared.path().eval(s, &mut q, &mut dq, &mut ddq);
        let (eq, edq, eddq) = quintic(s);
        assert!((q[0] - eq).abs() < 1e-12 && (q[1] + eq).abs() < 1e-12, "{s}");
        assert!((dq[0] - edq).abs() < 1e-10 && (ddq[0] - eddq).abs() < 1e-8, "{s}");
    }
    let (trace, metrics) = scenario.simulate("a", None, &AtomicBool::new(false)).unwrap();
    assert!(metrics.finished && trace.len() > 1000);
}

fn quintic(s: f64) -> (f64, f64, f64) {
    let s2 = s * s;
    (s2 * s * (10.0 - 15.0 * s + 6.0 * s2), 30.0 * s2 * (1.0 - 2.0 * s + s2), 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2))
}

const PANDA: &str = r#"
name = "panda"
[robot]
name = "panda"
[path.cartesian]
duration = 3.0
seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
circle = { centre = [0.5, 0.0, 0.3], radius = 0.05 }
[error]
unit = "mm"
[[runs]]
name = "a"
timing = "error"
"#;

#[test]
fn an_unreachable_cartesian_point_names_the_point() {
    let (key, message, line) = error_of("far", &PANDA.replace("[0.5, 0.0, 0.3]", "[2.5, 0.0, 0.3]"), None);
    assert_eq!(key, "path.cartesian", "{line}");
    assert!(message.contains("circle's point 0") && message.contains("out of reach"), "{line}");
    let (key, message, line) = error_of(
        "tool",
        &PANDA.replace("name = \"panda\"\n[path", "name = \"panda\"\ntool_frame = \"nose\"\n[path"),
        None,
    );
    assert_eq!(key, "robot.tool_frame", "{line}");
    assert!(message.contains("panda_hand_tcp"), "{line}");
    let (key, _, line) = error_of("seed", &PANDA.replace("1.571, 0.785]", "1.571]"), None);
    assert_eq!(key, "path.cartesian.seed", "{line}");
}

#[test]
fn the_panda_circle_is_drawn_within_a_millimetre_of_its_reference() {
    // Forward kinematics of the joint path from IK: the tool on the circle (independent of the
    // simulation), and the closed loop's tool error reported in mm.
    let dir = folder("panda_ok");
    std::fs::write(dir.join("ok.toml"), PANDA).unwrap();
    let scenario = Scenario::load(&dir.join("ok.toml")).unwrap();
    let (trace, metrics) = scenario.simulate("a", None, &AtomicBool::new(false)).unwrap();
    for row in trace.p_ref.chunks_exact(3).step_by(97) {
        let r = ((row[0] - 0.5).powi(2) + row[1].powi(2)).sqrt();
        assert!((r - 0.05).abs() < 1e-4 && (row[2] - 0.3).abs() < 1e-4, "{row:?}");
    }
    let worst = trace
        .p
        .chunks_exact(3)
        .zip(trace.p_ref.chunks_exact(3))
        .zip(&trace.error)
        .map(|((p, r), e)| (1000.0 * trajscale::distance(p, r) - e).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "the error is the tool distance in mm: {worst}");
    assert!(metrics.finished && metrics.max_error < 5.0, "{metrics:?}");
}
