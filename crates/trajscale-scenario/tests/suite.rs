//! The scenario crate's integration tests as one binary (one link instead of one per file). Run one
//! file's tests with `cargo test -p trajscale-scenario --release --test suite runs::`.

mod chains;
mod errors;
mod fuzz;
mod paper;
mod poses;
mod runs;
mod stretched;

/// A test file added to `tests/` but not declared above would silently never run (`autotests` is off).
#[test]
fn every_test_file_is_part_of_the_suite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let suite = std::fs::read_to_string(dir.join("suite.rs")).unwrap();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(module) = name.strip_suffix(".rs") else { continue };
        if module != "suite" {
            assert!(suite.contains(&format!("\nmod {module};\n")), "tests/{name} is not declared in tests/suite.rs");
        }
    }
}
