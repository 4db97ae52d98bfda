//! All-or-nothing output: files are written under temporary names in the output directory
//! and renamed into place only when every one of them has been written, so that a failed
//! command leaves no partial file behind.

use std::fs;
use std::path::{Path, PathBuf};

/// An output directory being filled.
pub struct OutDir {
    dir: PathBuf,
    /// (temporary path, final path), in the order written.
    pending: Vec<(PathBuf, PathBuf)>,
}

impl OutDir {
    /// Creates `dir` if needed and checks that a file can be created in it, before any
    /// long computation starts.
    pub fn prepare(dir: &Path) -> Result<Self, String> {
        let fail = |e: std::io::Error| format!("cannot write to {}: {e}", dir.display());
        fs::create_dir_all(dir).map_err(fail)?;
        let probe = dir.join(format!(".alsm-sim-probe-{}", std::process::id()));
        fs::write(&probe, b"").map_err(fail)?;
        fs::remove_file(&probe).map_err(fail)?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            pending: Vec::new(),
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// A temporary path for the file `name` that keeps its extension (the plot backends
    /// pick the image format from it), registered for the final rename.
    pub fn temp_path(&mut self, name: &str) -> PathBuf {
        let tmp = self.dir.join(format!(".tmp-{}-{name}", std::process::id()));
        self.pending.push((tmp.clone(), self.dir.join(name)));
        tmp
    }

    /// Writes `bytes` as `name` (under its temporary name for now).
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let tmp = self.temp_path(name);
        fs::write(&tmp, bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))
    }

    /// Renames every file into place.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, String> {
        let pending = std::mem::take(&mut self.pending);
        let mut done = Vec::with_capacity(pending.len());
        for (tmp, dst) in &pending {
            if !tmp.exists() {
                return Err(format!("{} was not written", dst.display()));
            }
        }
        for (tmp, dst) in pending {
            fs::rename(&tmp, &dst)
                .map_err(|e| format!("cannot rename into {}: {e}", dst.display()))?;
            done.push(dst);
        }
        Ok(done)
    }
}

impl Drop for OutDir {
    /// Whatever was not committed is removed.
    fn drop(&mut self) {
        for (tmp, _) in &self.pending {
            let _ = fs::remove_file(tmp);
        }
    }
}
