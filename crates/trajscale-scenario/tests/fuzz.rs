//! Fuzzing the scenario's readers: shipped scenarios mutated at random (cuts, repeats, adversarial
//! tokens: deep nesting, huge numbers, floats for counts; values swapped for values of other
//! types) must load and build, or fail with a one-line error naming the file; CSV paths and pose
//! CSVs with byte-order marks, CRLF, headers, comments and blank lines must keep every data row.
//! Case count: `FUZZ_CASES` (default 200).

use std::path::Path as FsPath;

use proptest::prelude::*;
use trajscale::Path;
use trajscale_scenario::{parse_csv_path, parse_pose_csv, Scenario};

const SOURCES: [&str; 6] = [
    include_str!("../../../python/trajscale/scenarios/ur5_pick_place.toml"),
    include_str!("../../../python/trajscale/scenarios/paper_sim1.toml"),
    include_str!("../../../python/trajscale/scenarios/paper_sim2.toml"),
    include_str!("../../../python/trajscale/scenarios/paper_compare.toml"),
    include_str!("../../../python/trajscale/scenarios/panda_circle.toml"),
    include_str!("../../../python/trajscale/scenarios/ur5_heavy_payload.toml"),
];

/// Values of every TOML type, huge, tiny and wrong, to put in place of a key's value.
const VALUES: &[&str] = &[
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-1",
    "0.5",
    "2.0",
    "18446744073709551616",
    "nan",
    "-inf",
    "true",
    "\"urdf\"",
    "\"\"",
    "[]",
    "[1e300, -1e300]",
    "[[1.0]]",
    "{}",
    "{ kind = \"x\" }",
    "1979-05-27T07:32:00Z",
];

const TOKENS: &[&str] = &[
    "\n[sim]\nsubsteps = 1e9\n",
    "\n[sim]\nsubsteps = 2.0\n",
    "\n[sim]\nsubsteps = 2.5\n",
    "\n[plant.payload]\nmass = 1e300\n",
    "\n[path.paper_circle]\nsamples = 1e15\n",
    "\n[scaler.nearest]\nsamples = 1e12\n",
    "= [[[[[[[[",
    "]]]]",
    "\"",
    "'''",
    "inf",
    "nan",
    "-0.0",
    "1e999",
    "99999999999999999999",
    "\u{feff}",
    "\r\n",
    "\n[[runs]]\nname = \"x\"\ntiming = \"error\"\n",
    "\n[path]\nallow_beyond_limits = true\n",
    "{a = {b = {c = {}}}}",
];

fn config() -> ProptestConfig {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(200);
    ProptestConfig::with_cases(cases)
}

fn at(text: &str, i: usize) -> usize {
    let mut i = i % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(text: &str, (kind, a, n): (u8, usize, usize)) -> String {
    let a = at(text, a);
    let b = at(text, a.saturating_add(n).min(text.len())).max(a);
    match kind % 4 {
        0 => format!("{}{}", &text[..a], &text[b..]),
        1 => format!("{}{}{}", &text[..a], text[a..b].repeat(1 + n % 5), &text[b..]),
        2 => format!("{}{}{}", &text[..a], TOKENS[n % TOKENS.len()], &text[a..]),
        _ => swap_value(text, a, VALUES[n % VALUES.len()]),
    }
}

/// `text` with the value of the first `key = value` line at or after byte `a` replaced by `value`.
fn swap_value(text: &str, a: usize, value: &str) -> String {
    let start = text[..a].rfind('\n').map_or(0, |i| i + 1);
    let mut offset = start;
    for line in text[start..].split_inclusive('\n') {
        if let Some(eq) = line.find(" = ").filter(|_| !line.trim_start().starts_with('#')) {
            let end = line.trim_end_matches(['\n', '\r']).len();
            return format!("{}{value}{}", &text[..offset + eq + 3], &text[offset + end..]);
        }
        offset += line.len();
    }
    text.to_string()
}

/// A CSV file's text as files come: optionally a byte-order mark, CRLF line ends, a `header`
/// line, and a comment and a blank line before every third data line.
fn csv_text(header: Option<&str>, lines: &[String], bom: bool, crlf: bool, comments: bool) -> String {
    let end = if crlf { "\r\n" } else { "\n" };
    let mut text = String::from(if bom { "\u{feff}" } else { "" });
    if let Some(header) = header {
        text += &format!("{header}{end}");
    }
    for (k, line) in lines.iter().enumerate() {
        if comments && k % 3 == 1 {
            text += &format!("# a comment{end}{end}");
        }
        text += &format!("{line}{end}");
    }
    text
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_scenarios_load_or_fail_in_one_line(source in 0..SOURCES.len(), edits in prop::collection::vec((any::<u8>(), any::<usize>(), 0usize..120), 1..4)) {
        let text = edits.iter().fold(SOURCES[source].to_string(), |t, e| mutate(&t, *e));
        match Scenario::parse(&text, "fuzz.toml", FsPath::new(".")) {
            Ok(scenario) => {
                // Building the first run (robot, path, checks) fails typed or succeeds.
                let run = &scenario.runs[0];
                if let Err(e) = scenario.prepare(run, run.settings.clone(), None) {
                    let line = e.to_string();
                    prop_assert!(line.starts_with("fuzz.toml") && !line.contains('\n') && line.len() < 2000, "{line}");
                }
            }
            Err(e) => {
                let line = e.to_string();
                prop_assert!(line.starts_with("fuzz.toml") && !line.contains('\n') && line.len() < 2000, "{line}");
            }
        }
    }

    #[test]
    fn csv_paths_keep_every_data_row(
        rows in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 2), 2..20),
        bom in any::<bool>(),
        crlf in any::<bool>(),
        header in any::<bool>(),
        comments in any::<bool>(),
    ) {
        let lines: Vec<String> =
            rows.iter().enumerate().map(|(k, row)| format!("{}, {}, {}", 0.5 * k as f64, row[0], row[1])).collect();
        let text = csv_text(header.then_some("time, q1, q2"), &lines, bom, crlf, comments);
        let path = parse_csv_path(&text, 2).map_err(|(row, m)| TestCaseError::fail(format!("row {row}: {m}")))?;
        // Every row is a knot at its own time (the independent reference: the rows written).
        prop_assert_eq!(path.knots().len(), rows.len());
        prop_assert!((path.duration() - 0.5 * (rows.len() - 1) as f64).abs() < 1e-12);
        let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for (k, row) in rows.iter().enumerate() {
            path.eval(0.5 * k as f64, &mut q, &mut dq, &mut ddq);
            prop_assert!((q[0] - row[0]).abs() < 1e-9 && (q[1] - row[1]).abs() < 1e-9, "row {k}: {q:?} vs {row:?}");
        }
    }

    #[test]
    fn pose_csvs_keep_every_data_row(
        rows in prop::collection::vec((prop::array::uniform3(-2.0f64..2.0), prop::array::uniform4(0.1f64..1.0)), 2..20),
        bom in any::<bool>(),
        crlf in any::<bool>(),
        header in any::<bool>(),
        comments in any::<bool>(),
    ) {
        let lines: Vec<String> = rows
            .iter()
            .enumerate()
            .map(|(k, (p, q))| format!("{}, {}, {}, {}, {}, {}, {}, {}", k as f64, p[0], p[1], p[2], q[0], q[1], q[2], q[3]))
            .collect();
        let text = csv_text(header.then_some("t, x, y, z, qx, qy, qz, qw"), &lines, bom, crlf, comments);
        let samples = parse_pose_csv(&text, 2.0).map_err(|(row, m)| TestCaseError::fail(format!("row {row}: {m}")))?;
        // Every row written is a sample, its times scaled onto [0, 2] s.
        prop_assert_eq!(samples.points.len(), rows.len());
        for (k, (p, q)) in rows.iter().enumerate() {
            prop_assert!((samples.times[k] - 2.0 * k as f64 / (rows.len() - 1) as f64).abs() < 1e-12);
            prop_assert_eq!(samples.points[k], *p);
            prop_assert_eq!(samples.orientations.as_ref().unwrap()[k], *q);
        }
    }

    #[test]
    fn pose_csv_text_of_any_kind_parses_or_names_the_row(cells in prop::collection::vec(prop_oneof![Just("1".to_string()), Just("x".to_string()), Just("0".to_string()), Just("nan".to_string()), Just("1e999".to_string()), Just("".to_string()), Just("\u{feff}2".to_string()), "[0-9.,e\\-]{0,12}"], 0..40), seps in prop::collection::vec(prop_oneof![Just(","), Just("\n"), Just("\r\n"), Just(", ")], 0..40)) {
        let text: String = cells.iter().zip(seps.iter().cycle()).map(|(c, s)| format!("{c}{s}")).collect();
        if let Err((_, message)) = parse_pose_csv(&text, 1.0) {
            prop_assert!(!message.contains('\n') && message.len() < 500, "{message}");
        }
    }

    #[test]
    fn csv_text_of_any_kind_parses_or_names_the_row(cells in prop::collection::vec(prop_oneof![Just("1".to_string()), Just("x".to_string()), Just("nan".to_string()), Just("1e999".to_string()), Just("".to_string()), Just("\u{feff}2".to_string()), "[0-9.,e\\-]{0,12}"], 0..30), seps in prop::collection::vec(prop_oneof![Just(","), Just("\n"), Just("\r\n"), Just(", ")], 0..30)) {
        let text: String = cells.iter().zip(seps.iter().cycle()).map(|(c, s)| format!("{c}{s}")).collect();
        if let Err((_, message)) = parse_csv_path(&text, 2) {
            prop_assert!(!message.contains('\n') && message.len() < 500, "{message}");
        }
    }
}

#[test]
fn a_deeply_nested_toml_is_refused_in_one_line() {
    let text = format!("name = \"x\"\na = {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    let err = Scenario::parse(&text, "deep.toml", FsPath::new(".")).unwrap_err().to_string();
    assert!(err.starts_with("deep.toml: is not valid TOML"), "{err}");
}
