//! Shared by the integration tests that build and run C against `libalsm.a`.
#![allow(dead_code)] // each test binary uses a different part

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root: the crates whose tests use these helpers, ffi/ and sim/, sit one
/// level below it.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crate is in the repository")
        .to_path_buf()
}

/// Builds `libalsm.a` (the `capi/` crate, release profile) for `target` (None: the host)
/// in a target directory of its own, and returns the library's path. `target/debug/lib*.a`
/// is not what `cargo test` just built, so the tests never link that (TOOLCHAIN pitfall 4).
pub fn build_staticlib(target: Option<&str>) -> PathBuf {
    build_staticlib_profile(target, true)
}

/// As `build_staticlib`, in the release profile or (`release` false) the debug one.
pub fn build_staticlib_profile(target: Option<&str>, release: bool) -> PathBuf {
    cargo_build_capi(target, release, None, "capi")
}

/// As `build_staticlib`, with only `features` (`--no-default-features --features
/// features`), in the target directory `dir` under the tests' temporary directory. The
/// build writes its own header to `include/alsm.h` beside the library (capi/build.rs).
pub fn build_staticlib_features(target: Option<&str>, features: &str, dir: &str) -> PathBuf {
    cargo_build_capi(target, true, Some(features), dir)
}

fn cargo_build_capi(
    target: Option<&str>,
    release: bool,
    features: Option<&str>,
    dir: &str,
) -> PathBuf {
    let target_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(root())
        .args(["build", "--quiet", "--manifest-path", "capi/Cargo.toml"])
        .arg("--target-dir")
        .arg(&target_dir);
    if release {
        cmd.arg("--release");
    }
    if let Some(t) = target {
        cmd.args(["--target", t]);
    }
    if let Some(f) = features {
        cmd.args(["--no-default-features", "--features", f]);
    }
    let status = cmd.status().expect("run cargo build for capi/");
    assert!(status.success(), "building libalsm.a failed");
    let profile = if release { "release" } else { "debug" };
    let dir = match target {
        Some(t) => target_dir.join(t).join(profile),
        None => target_dir.join(profile),
    };
    let lib = dir.join("libalsm.a");
    assert!(lib.exists(), "{} missing", lib.display());
    lib
}

/// The host's target triple, from `rustc -vV` (tests do not get cargo's TARGET variable).
fn host_triple() -> String {
    let out = Command::new("rustc")
        .arg("-vV")
        .output()
        .expect("run rustc -vV");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("rustc -vV prints the host")
        .to_string()
}

/// The host C compiler, as the `cc` crate finds it (honours CC and CFLAGS).
fn host_compiler() -> cc::Tool {
    let host = host_triple();
    cc::Build::new()
        .cargo_metadata(false)
        .target(&host)
        .host(&host)
        .opt_level(2)
        .warnings(false)
        .get_compiler()
}

/// Compiles `sources` (C99, strict warnings as errors) against `include/alsm.h` and links
/// them with `lib` into `out`. `extra` is passed to the compiler (e.g. sanitizer flags).
pub fn compile_c(sources: &[&Path], lib: &Path, out: &Path, extra: &[&str]) {
    let compiler = host_compiler();
    let mut cmd = compiler.to_command();
    cmd.args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"])
        .arg("-I")
        .arg(root().join("include"))
        .args(extra)
        .args(sources)
        .arg(lib)
        // --gc-sections drops what the programs do not call (tests/plain_link.rs links
        // without it); libm serves the C examples' own maths.
        .args(["-Wl,--gc-sections", "-lm", "-o"])
        .arg(out);
    let output = cmd.output().expect("run the C compiler");
    assert!(
        output.status.success(),
        "C compile failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The standard output of `tool args path` (readelf, objdump), which must succeed.
pub fn tool_output(tool: &str, args: &[&str], path: &Path) -> String {
    let out = Command::new(tool)
        .args(args)
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("run {tool}: {e}"));
    assert!(out.status.success(), "{tool} {}", path.display());
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs a program and returns (exit code, stdout).
pub fn run(program: &Path) -> (i32, String) {
    let output = Command::new(program).output().expect("run the C program");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
    )
}

/// The `test <i> object <k> predicted <p> ...` lines that the learning programs print, as
/// (object, predicted) pairs.
pub fn test_reaches(out: &str) -> Vec<(u32, u32)> {
    out.lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.first() == Some(&"test")).then(|| (w[3].parse().unwrap(), w[5].parse().unwrap()))
        })
        .collect()
}

/// The symbol table of an object, archive or image (`readelf -s`, binutils).
pub fn symbols(path: &Path) -> String {
    tool_output("readelf", &["-s", "-W"], path)
}

/// The first fenced block of `lang` in a markdown file of the repository.
pub fn first_block(doc: &str, lang: &str) -> String {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    text.split(&format!("```{lang}\n"))
        .nth(1)
        .and_then(|s| s.split("```").next())
        .unwrap_or_else(|| panic!("no ```{lang} block in {doc}"))
        .to_string()
}
