//! What every CLI test file needs: run the built binary, and a fresh scratch directory.

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs the `golfsim` binary built for these tests with `args`.
pub fn golfsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_golfsim"))
        .args(args)
        .output()
        .expect("golfsim runs")
}

/// An empty directory `golfsim-{suite}-{name}-{pid}-{k}` under the system's temporary
/// directory, `k` counting the calls of this process: tests of one file run in parallel in
/// one process, so two that share a `name` (the two shaft-profile experiments) must not
/// share, and wipe, one directory.
pub fn temp_dir(suite: &str, name: &str) -> PathBuf {
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, Ordering::Relaxed);
    let dir =
        std::env::temp_dir().join(format!("golfsim-{suite}-{name}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
