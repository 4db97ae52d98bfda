//! The C programs of c_examples/host/, built with AddressSanitizer and
//! UndefinedBehaviorSanitizer against a freshly built libalsm.a, and run. The test proves
//! the sanitizers were linked by finding their runtime symbols (`__asan_init`,
//! `__ubsan_handle_*`) in each binary.
//!
//! It builds its own libalsm.a (TOOLCHAIN pitfall 4: target/debug/libalsm.a is not what
//! `cargo test` just built) with a nested `cargo build -p alsm-capi --release`.
#![cfg(not(miri))] // spawns processes

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Builds libalsm.a for the host in its own target directory and returns its path.
fn build_capi(dir: &str) -> PathBuf {
    let target_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "-p", "alsm-capi", "--release", "--target-dir"])
        .arg(&target_dir)
        .current_dir(root())
        .status()
        .expect("run cargo");
    assert!(status.success(), "cargo build -p alsm-capi failed");
    let lib = target_dir.join("release/libalsm.a");
    assert!(lib.exists(), "{} missing", lib.display());
    lib
}

fn symbols(binary: &Path) -> String {
    let out = Command::new("readelf")
        .args(["-s", "-W"])
        .arg(binary)
        .output()
        .expect("run readelf (binutils)");
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn c_examples_run_clean_under_asan_and_ubsan() {
    let lib = build_capi("sanitizers");
    let out_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sanitizers-bin");
    std::fs::create_dir_all(&out_dir).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let mut sources: Vec<PathBuf> = std::fs::read_dir(root().join("c_examples/host"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "c"))
        .collect();
    sources.sort();
    assert!(
        sources.iter().any(|p| p.ends_with("two_slot.c")),
        "the two-slot example is missing"
    );
    for src in &sources {
        let name = src.file_stem().unwrap().to_string_lossy().into_owned();
        let bin = out_dir.join(format!("{name}-asan"));
        let status = Command::new(&cc)
            .args([
                "-std=c11",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-g",
                "-O1",
                "-fno-omit-frame-pointer",
                "-fsanitize=address,undefined",
                "-fno-sanitize-recover=all",
            ])
            .arg("-I")
            .arg(root().join("include"))
            .arg(src)
            .arg(&lib)
            .args(["-Wl,--gc-sections", "-lm", "-o"])
            .arg(&bin)
            .status()
            .expect("run the C compiler");
        assert!(status.success(), "{name}: compile failed");
        // The proof that the sanitizers are in the binary.
        let syms = symbols(&bin);
        assert!(
            syms.contains("__asan_init"),
            "{name}: AddressSanitizer not linked"
        );
        assert!(
            syms.contains("__ubsan_handle_"),
            "{name}: UndefinedBehaviorSanitizer not linked"
        );
        let run = Command::new(&bin)
            .env(
                "ASAN_OPTIONS",
                "detect_leaks=1:abort_on_error=0:halt_on_error=1",
            )
            .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
            .output()
            .expect("run the example");
        let stdout = String::from_utf8_lossy(&run.stdout);
        let stderr = String::from_utf8_lossy(&run.stderr);
        println!("{name} (asan+ubsan, __asan_init linked): {stdout}");
        assert!(
            run.status.success()
                && !stderr.contains("runtime error")
                && !stderr.contains("ERROR: AddressSanitizer"),
            "{name} failed: {:?}\n{stdout}\n{stderr}",
            run.status
        );
    }
}
