//! A host program links `libalsm.a` the way any static C library is linked,
//! `cc -std=c99 prog.c libalsm.a -lm`, with no `--gc-sections` or other extra flag, in the
//! release and the debug build of the library, and runs as it does when linked with
//! `--gc-sections`. (The library defines `rust_eh_personality` on hosted targets for this:
//! see capi/src/lib.rs.)

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// `$CC -std=c99 -I include source lib -lm -o out`, nothing else (CC defaults to `cc`).
fn link_plain(source: &Path, lib: &Path, out: &Path) {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let output = Command::new(&cc)
        .arg("-std=c99")
        .arg("-I")
        .arg(common::root().join("include"))
        .arg(source)
        .arg(lib)
        .arg("-lm")
        .arg("-o")
        .arg(out)
        .output()
        .unwrap_or_else(|e| panic!("run {cc}: {e}"));
    assert!(
        output.status.success(),
        "plain link of {} with {} failed:\n{}",
        source.display(),
        lib.display(),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn exe(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

#[test]
#[cfg_attr(miri, ignore)] // spawns processes
fn plain_link_runs_like_the_gc_sections_link() {
    let source = common::root().join("c_examples/host/learn_two_objects.c");

    // The usual link of the other C tests, as the reference.
    let release = common::build_staticlib(None);
    let reference = exe("learn_two_objects_gc");
    common::compile_c(&[&source], &release, &reference, &[]);
    let (code, expected) = common::run(&reference);
    assert_eq!(code, 0, "{expected}");
    assert_eq!(common::test_reaches(&expected).len(), 20, "{expected}");

    let debug = common::build_staticlib_profile(None, false);
    for (lib, name) in [(&release, "plain_release"), (&debug, "plain_debug")] {
        let program = exe(name);
        link_plain(&source, lib, &program);
        let (code, out) = common::run(&program);
        assert_eq!(code, 0, "{name}: {out}");
        // The same predictions, ambiguities and score, line for line.
        assert_eq!(out, expected, "{name} differs from the --gc-sections link");
    }
}
