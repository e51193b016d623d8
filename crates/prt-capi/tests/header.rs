//! include/prt_energy.h is what cbindgen (0.29, cbindgen.toml) makes of
//! the crate now. `PRT_BLESS=1 cargo test -p prt-capi --test header`
//! rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .unwrap()
        .write(&mut generated);
    let path = dir.join("include/prt_energy.h");
    if std::env::var_os("PRT_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is stale: run PRT_BLESS=1 cargo test -p prt-capi --test header and commit it",
        path.display()
    );
}
