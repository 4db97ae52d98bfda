//! include/alsm.h must be exactly what cbindgen generates from src/ffi.rs now, and hold
//! nothing but the C API.

use std::path::PathBuf;

fn generated() -> String {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(&root)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).unwrap()
}

#[test]
#[cfg_attr(miri, ignore)] // runs cargo metadata
fn committed_header_is_fresh() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let committed = std::fs::read_to_string(root.join("include/alsm.h")).unwrap();
    let fresh = generated();
    if std::env::var_os("ALSM_BLESS").is_some() {
        std::fs::write(root.join("include/alsm.h"), &fresh).unwrap();
        return;
    }
    assert!(
        committed == fresh,
        "include/alsm.h is stale: run `ALSM_BLESS=1 cargo test --test header` \
         (or cbindgen --config cbindgen.toml --crate alsm --output include/alsm.h)"
    );
}

#[test]
#[cfg_attr(miri, ignore)]
fn header_holds_only_the_c_api() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(root.join("include/alsm.h")).unwrap();
    for line in header.lines() {
        if let Some(rest) = line.strip_prefix("#define ") {
            assert!(rest.starts_with("ALSM_"), "non-API define leaked: {line}");
        }
        if let Some(rest) = line.strip_prefix("typedef struct ") {
            assert!(rest.starts_with("alsm_"), "non-API type leaked: {line}");
        }
    }
    for f in [
        "alsm_init",
        "alsm_step",
        "alsm_reward",
        "alsm_predict",
        "ALSM_STATE_SIZE",
    ] {
        assert!(header.contains(f), "{f} missing");
    }
}

/// `ALSM_STATUS_CODES`, the Rust-only list the fuzzers and tests check return codes against,
/// holds exactly the status codes the header defines (ALSM_OK and every ALSM_ERR_*).
#[test]
#[cfg_attr(miri, ignore)]
fn the_status_code_list_is_the_headers() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(root.join("include/alsm.h")).unwrap();
    let mut defined: Vec<i32> = header
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter(|d| d.starts_with("ALSM_ERR_") || d.starts_with("ALSM_OK "))
        .map(|d| d.split_whitespace().nth(1).unwrap().parse().unwrap())
        .collect();
    defined.sort_unstable();
    let mut listed = alsm::ffi::ALSM_STATUS_CODES.to_vec();
    listed.sort_unstable();
    assert_eq!(defined, listed);
    assert!(defined.len() > 10, "{defined:?}");
}
