//! The C programs of c_examples/host/, built with AddressSanitizer and
//! UndefinedBehaviorSanitizer against a freshly built libalsm.a, and run. The test proves
//! the sanitizers were linked by finding their runtime symbols (`__asan_init`,
//! `__ubsan_handle_*`) in each binary.
//!
//! It builds its own libalsm.a (TOOLCHAIN pitfall 4) with `common::build_staticlib`, and
//! compiles with `common::compile_c` (C99, -Wall -Wextra -Wpedantic -Werror) plus the
//! sanitizer flags.
#![cfg(not(miri))] // spawns processes

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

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
    let lib = common::build_staticlib(None);
    let out_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sanitizers-bin");
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut sources: Vec<PathBuf> = std::fs::read_dir(common::root().join("c_examples/host"))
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
        common::compile_c(
            &[src.as_path()],
            &lib,
            &bin,
            &[
                "-g",
                "-O1",
                "-fno-omit-frame-pointer",
                "-fsanitize=address,undefined",
                "-fno-sanitize-recover=all",
            ],
        );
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
