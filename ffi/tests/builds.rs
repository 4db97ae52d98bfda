//! Builds of libalsm.a with fewer features (capi/ `--no-default-features --features ...`):
//! each writes its own header beside the library, with `ALSM_FEATURES` set to what it holds,
//! and refuses what it left out with ALSM_ERR_NOT_BUILT, the state unchanged. The C program
//! ffi/tests/builds.c is compiled against each build's header and run.
#![cfg(not(miri))] // builds and runs programs

mod common;

use alsm_ffi::*;
use std::path::{Path, PathBuf};

/// The build's header: beside the library, in include/.
fn header_of(lib: &Path) -> PathBuf {
    lib.parent().unwrap().join("include/alsm.h")
}

/// The `#define ALSM_FEATURES` value of a header.
fn features_define(header: &Path) -> u32 {
    let text = std::fs::read_to_string(header).unwrap();
    let values: Vec<u32> = text
        .lines()
        .filter_map(|l| l.strip_prefix("#define ALSM_FEATURES "))
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(values.len(), 1, "{}", header.display());
    values[0]
}

/// Compiles ffi/tests/builds.c against `lib` and its own header, runs it with `blobs` as
/// arguments, and returns its output after checking that every check passed.
fn run_program(lib: &Path, name: &str, blobs: &[PathBuf]) -> String {
    let exe = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let src = common::root().join("ffi/tests/builds.c");
    // `-iquote` puts the build's header before include/ for `#include "alsm.h"`.
    let include = header_of(lib).parent().unwrap().to_path_buf();
    let include = include.to_str().unwrap();
    common::compile_c(&[&src], lib, &exe, &["-iquote", include]);
    let out = std::process::Command::new(&exe)
        .args(blobs)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success() && !text.contains("FAIL"),
        "{name}:\n{text}"
    );
    text
}

/// A blob saved by the default build (both arithmetics, every rule option, any inhibitory
/// ratio) into a file.
fn blob_file(arithmetic: u32, rule: u32, inhibitory_ratio: f32, name: &str) -> PathBuf {
    let mut state = Box::new(alsm_t::zeroed());
    let mut buf = vec![0u8; ALSM_SAVE_MAX_SIZE];
    let mut written = 0usize;
    // SAFETY: every pointer is to a live local of the size passed.
    unsafe {
        let mut cfg = std::mem::zeroed::<alsm_config_t>();
        assert_eq!(alsm_config_default(&mut cfg), ALSM_OK);
        cfg.arithmetic = arithmetic;
        cfg.rule = rule;
        cfg.inhibitory_ratio = inhibitory_ratio;
        assert_eq!(alsm_init(&mut *state, &cfg), ALSM_OK);
        let save = alsm_save(&*state, buf.as_mut_ptr(), buf.len(), &mut written);
        assert_eq!(save, ALSM_OK);
    }
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, &buf[..written]).unwrap();
    path
}

/// The default build writes the committed header unchanged.
#[test]
fn the_default_build_writes_the_committed_header() {
    let lib = common::build_staticlib(None);
    let committed = std::fs::read_to_string(common::root().join("include/alsm.h")).unwrap();
    assert_eq!(std::fs::read_to_string(header_of(&lib)).unwrap(), committed);
    assert_eq!(features_define(&header_of(&lib)), ALSM_FEATURES);
    assert_eq!(
        alsm_features(),
        ALSM_FEATURES,
        "this crate's tests use every feature"
    );
}

/// The f32-only build (no persistence, no rule options, only the default excitatory count,
/// no state check) and a fixed-point build with persistence and the state check but without
/// rule options or other counts, one after the other in one target directory.
#[test]
fn single_arithmetic_builds_refuse_what_they_left_out() {
    let lib = common::build_staticlib_features(None, "f32", "capi-builds");
    assert_eq!(features_define(&header_of(&lib)), ALSM_FEATURE_F32);
    let out = run_program(&lib, "builds-f32", &[]);
    assert!(out.starts_with("features 1\n"), "{out}");
    assert!(out.contains("ok save without persist"), "{out}");
    assert!(out.contains("ok verify without integrity"), "{out}");
    assert!(
        out.contains("ok init with another excitatory count"),
        "{out}"
    );

    // Blobs this build cannot load: an f32 state, a fixed-point one with a rule option, and
    // a fixed-point one of another excitatory count (60 of 150 neurons).
    let blobs = [
        blob_file(ALSM_ARITHMETIC_F32, 0, 0.6, "f32.blob"),
        blob_file(
            ALSM_ARITHMETIC_FIXED,
            ALSM_RULE_LEAKY_OUTPUT,
            0.6,
            "fixed-rule.blob",
        ),
        blob_file(ALSM_ARITHMETIC_FIXED, 0, 1.5, "fixed-ratio.blob"),
    ];
    let lib = common::build_staticlib_features(None, "fixed,persist,integrity", "capi-builds");
    assert_eq!(
        features_define(&header_of(&lib)),
        ALSM_FEATURE_FIXED | ALSM_FEATURE_PERSIST | ALSM_FEATURE_INTEGRITY
    );
    let out = run_program(&lib, "builds-fixed", &blobs);
    assert!(out.starts_with("features 38\n"), "{out}");
    assert!(out.contains("ok the state still verifies"), "{out}");
    assert!(
        out.contains("ok init with another excitatory count"),
        "{out}"
    );
    let refused = out
        .matches("ok load of a blob this build cannot hold")
        .count();
    assert_eq!(refused, 3, "{out}");
}
