//! The benchmarks' private folders under the system temp dir (a `tempfile::TempDir`,
//! removed on drop), named `formation-bench-<label>-<random>` so that a leftover is
//! recognisable.

use anyhow::Context;
use tempfile::TempDir;

/// A fresh, empty folder for one benchmark run.
pub fn new(label: &str) -> anyhow::Result<TempDir> {
    let prefix = format!("formation-bench-{label}-");
    tempfile::Builder::new()
        .prefix(&prefix)
        .tempdir()
        .with_context(|| format!("cannot create a temporary folder {prefix}*"))
}
