//! The committed header `include/trajscale.h` is exactly what cbindgen generates from the source.
//! `TRAJSCALE_BLESS=1 cargo test -p trajscale-c --test header` rewrites it.

use std::path::Path;

fn generate() -> String {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("read cbindgen.toml");
    // Parse the crate's own sources (following `mod`s) without running `cargo metadata`.
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(crate_dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen failed to generate the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("the header is UTF-8")
}

#[test]
fn committed_header_is_up_to_date() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/trajscale.h");
    let generated = generate();
    if std::env::var_os("TRAJSCALE_BLESS").is_some_and(|v| v != "0") {
        std::fs::write(&path, &generated).expect("write the header");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(generated.lines().count()))
            + 1;
        panic!(
            "{} is stale (first difference at line {line}).\n\
             Regenerate it with: TRAJSCALE_BLESS=1 cargo test -p trajscale-c --test header",
            path.display()
        );
    }
}
