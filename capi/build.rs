//! Writes the header of this build of libalsm.a beside it: `include/alsm.h` in the directory
//! of the library (`capi/target/[T/]release/include/alsm.h`). It is the committed
//! include/alsm.h, which describes the default build, with the one line that differs
//! between builds, `#define ALSM_FEATURES`, set to this build's features, so that C code
//! compiled with `-I capi/target/T/release/include` can `#if` on what its library holds.

use std::path::{Path, PathBuf};

/// The line of the committed header that names the default build's features.
const DEFAULT_LINE: &str = "#define ALSM_FEATURES 63";

/// The ALSM_FEATURE_* bits of the features cargo enabled for this build (the values are
/// those of ffi/src/lib.rs; `ffi/tests/builds.rs` compiles C against each header to check).
fn features() -> u32 {
    // Bit k is the k-th name; cargo names a feature `a-b` CARGO_FEATURE_A_B.
    [
        "F32",
        "FIXED",
        "PERSIST",
        "RULES",
        "INHIBITORY_RATIOS",
        "INTEGRITY",
    ]
    .iter()
    .enumerate()
    .filter(|(_, f)| std::env::var_os(format!("CARGO_FEATURE_{f}")).is_some())
    .map(|(bit, _)| 1 << bit)
    .sum()
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let committed = manifest.join("../include/alsm.h");
    println!("cargo:rerun-if-changed={}", committed.display());
    println!("cargo:rerun-if-changed=build.rs");
    let text = std::fs::read_to_string(&committed).expect("read include/alsm.h");
    assert!(
        text.lines().filter(|l| *l == DEFAULT_LINE).count() == 1,
        "include/alsm.h has no single `{DEFAULT_LINE}` line"
    );
    let header = text.replace(
        DEFAULT_LINE,
        &format!("#define ALSM_FEATURES {}", features()),
    );
    // OUT_DIR is <target dir>/[T/]<profile>/build/<package>-<hash>/out; the library is
    // written to <target dir>/[T/]<profile>.
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let lib_dir: &Path = out
        .ancestors()
        .nth(3)
        .expect("OUT_DIR is inside the target dir");
    let dir = lib_dir.join("include");
    std::fs::create_dir_all(&dir).expect("create the header directory");
    let path = dir.join("alsm.h");
    // Written only when it differs, so that an unchanged header does not make cargo run
    // this script again on every build (see below).
    if std::fs::read_to_string(&path).ok().as_deref() != Some(header.as_str()) {
        std::fs::write(&path, &header).expect("write the build's alsm.h");
    }
    // Builds with other features share this path. cargo keeps each feature set's script
    // run, so without this a switch back to features built before would keep the header of
    // the last other build; with it, a header written since this run makes cargo run the
    // script again.
    println!("cargo:rerun-if-changed={}", path.display());
}
