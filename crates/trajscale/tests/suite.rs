//! The core's integration tests as one binary: one link instead of one per file, which was most of
//! `make test`'s compile time. `alloc.rs` stays a binary of its own (it holds the only test there,
//! so nothing else allocates on its thread while it counts). Run one file's tests with
//! `cargo test -p trajscale --release --test suite deadline::`.

#[path = "common/alloc_counter.rs"]
mod alloc_counter;

mod controller;
mod deadline;
mod finite_magnitudes;
mod fuzz_urdf;
mod governor;
mod hardening;
mod layers;
mod multibody;
mod paths;
mod plant;
mod poses;
mod presets;
mod properties;
mod rate_profile;
mod robot;
mod sim;
mod sources;
mod speed_aware;
mod time_scaler;
mod tracking;

/// A test file added to `tests/` but not declared above would silently never run (`autotests` is off).
#[test]
fn every_test_file_is_part_of_the_suite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let suite = std::fs::read_to_string(dir.join("suite.rs")).unwrap();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(module) = name.strip_suffix(".rs") else { continue };
        if module == "suite" || module == "alloc" {
            continue;
        }
        assert!(suite.contains(&format!("\nmod {module};\n")), "tests/{name} is not declared in tests/suite.rs");
    }
}
