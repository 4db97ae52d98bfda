//! What the tests that run the binary share: the binary, and a scratch directory per test.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The alsm-sim binary Cargo built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_alsm-sim"))
}

/// A fresh, empty directory `group/name` in the target's scratch space.
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The names of the files in `dir`, sorted. (Not every test file lists a directory.)
#[allow(dead_code)]
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
