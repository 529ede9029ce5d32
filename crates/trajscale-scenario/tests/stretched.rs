//! The equal-time baseline and the `[unknowns]` table: a run stretched to a travel time equals,
//! independently, the plan built for that duration and run at its own timing; `[unknowns]` is
//! read with its key paths checked.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use trajscale_scenario::{simulate_many, Scenario, Value};

fn shipped(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../python/trajscale/scenarios/{name}.toml"));
    Scenario::load(&path).unwrap()
}

#[test]
fn a_stretched_run_is_the_plan_planned_for_that_time() {
    let paper = shipped("paper_sim2");
    let cancel = AtomicBool::new(false);
    for name in ["scaled", "nearest"] {
        let (_, metrics) = paper.simulate(name, None, &cancel).unwrap();
        let t = metrics.travel_time;
        let twin = paper.stretched_variants(paper.find(name).unwrap(), &[vec![]], &[t]).unwrap();
        assert_eq!(twin[0].as_ref().unwrap().stretch(), Some(t));
        let twin = simulate_many(&twin, 1, &cancel).remove(0).unwrap();
        let planned = vec![("path.paper_circle.duration".to_string(), Some(Value::Float(t)))];
        let reference = paper.variants(paper.find("none").unwrap(), &[planned], None).unwrap();
        let reference = simulate_many(&reference, 1, &cancel).remove(0).unwrap();
        assert!(twin.finished && (twin.travel_time - t).abs() < 1e-9, "{name}: {}", twin.travel_time);
        for (a, b) in [
            (twin.travel_time, reference.travel_time),
            (twin.max_error_2nd_half, reference.max_error_2nd_half),
            (twin.rms_error, reference.rms_error),
            (twin.path_length, reference.path_length),
        ] {
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{name}: {a} against {b}");
        }
    }
}

#[test]
fn a_stretched_run_needs_a_positive_time_and_one_per_row() {
    let paper = shipped("paper_sim2");
    let run = paper.find("scaled").unwrap();
    let bad = paper.stretched_variants(run, &[vec![]], &[0.0]).unwrap().remove(0).unwrap_err();
    assert_eq!(bad.key, "stretched");
    assert!(paper.stretched_variants(run, &[vec![], vec![]], &[1.0]).is_err());
}

fn with_unknowns(table: &str) -> Result<Scenario, trajscale_scenario::Error> {
    let text = format!(
        "name = \"u\"\n{table}\n[robot]\nname = \"positioning_tool\"\n[path.paper_circle]\n[[runs]]\nname = \"a\"\ntiming = \"none\"\n"
    );
    Scenario::parse(&text, "u.toml", Path::new("."))
}

#[test]
fn unknowns_are_read_and_checked() {
    let s = with_unknowns("[unknowns]\npayload = [0.0, 0.5]\nlimit_scale = [1.0]").unwrap();
    assert_eq!(s.unknowns.payload, vec![0.0, 0.5]);
    assert!(s.unknowns.friction.is_empty());
    assert!(with_unknowns("").unwrap().unknowns.payload.is_empty());
    for (table, key) in [
        ("[unknowns]\npayload = [0.0, -1.0]", "unknowns.payload[1]"),
        ("[unknowns]\nlimit_scale = [0.0]", "unknowns.limit_scale[0]"),
        ("[unknowns]\nfriction = [1.0, 1.0]", "unknowns.friction[1]"),
        ("[unknowns]\nmass = [1.0]", "unknowns.mass"),
        ("unknowns = 3", "unknowns"),
    ] {
        let err = with_unknowns(table).unwrap_err();
        assert_eq!(err.key, key, "{table}: {err}");
        assert_eq!(err.file, "u.toml");
    }
}
