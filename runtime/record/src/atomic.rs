//! Writing output files so that a reader never finds half of one: each file is
//! written to a hidden temporary name in the same folder (`.NAME.tmp`, mode 0600)
//! and renamed into place only once every byte was written; a failed write removes
//! its temporary file.
//!
//! Several files that belong together are [`Staged`] first and committed together,
//! so that a failure (a full disk) leaves none of them rather than a complete
//! report beside a truncated trajectory.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

/// A file of the output folder that could not be written, and why (the cause is
/// part of the message, and so not also given as `source()`, which would repeat it).
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {cause}", path.display())]
pub struct OutputWriteError {
    pub path: PathBuf,
    pub cause: io::Error,
}

impl OutputWriteError {
    /// The error for `path`, saying so when the cause is that its folder is gone
    /// (a bare "No such file or directory" would not tell which was missing).
    pub fn new(path: &Path, source: io::Error) -> OutputWriteError {
        let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
        let source = match folder {
            Some(dir) if source.kind() == io::ErrorKind::NotFound && !dir.is_dir() => {
                io::Error::new(
                    io::ErrorKind::NotFound,
                    format!("the output folder {} no longer exists", dir.display()),
                )
            }
            _ => source,
        };
        OutputWriteError {
            path: path.to_path_buf(),
            cause: source,
        }
    }
}

/// A file written completely under its temporary name, not yet in place; dropping
/// it uncommitted removes the temporary file.
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    committed: bool,
}

/// The temporary name of `path`: `.NAME.tmp` beside it.
pub fn temporary_name(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(Default::default, |n| {
        let mut hidden = std::ffi::OsString::from(".");
        hidden.push(n);
        hidden.push(".tmp");
        hidden
    });
    path.with_file_name(name)
}

/// Writes `body` to `path`'s temporary name (a new file of mode 0600: a stale one, or
/// a symbolic link planted there, is removed first and never written through),
/// flushed; on failure the temporary file is removed.
pub fn stage(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<Staged, OutputWriteError> {
    let staged = Staged {
        tmp: temporary_name(path),
        path: path.to_path_buf(),
        committed: false,
    };
    let write = || -> io::Result<()> {
        match fs::remove_file(&staged.tmp) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(&staged.tmp)?;
        let mut w = BufWriter::new(file);
        body(&mut w)?;
        w.into_inner().map_err(io::IntoInnerError::into_error)?;
        Ok(())
    };
    // On error `staged` is dropped here, which removes the partial file.
    write().map_err(|source| OutputWriteError::new(path, source))?;
    Ok(staged)
}

impl Staged {
    /// The final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file into place.
    pub fn commit(mut self) -> Result<(), OutputWriteError> {
        fs::rename(&self.tmp, &self.path).map_err(|e| OutputWriteError::new(&self.path, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes one file atomically: [`stage`], then commit.
pub fn write_atomic(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), OutputWriteError> {
    stage(path, body)?.commit()
}

/// Commits files staged together, in order; if one cannot be renamed, those already
/// in place are removed again and the rest discarded, so that none of them is left.
pub fn commit_all(files: Vec<Staged>) -> Result<(), OutputWriteError> {
    let mut done: Vec<PathBuf> = Vec::new();
    for file in files {
        let path = file.path().to_path_buf();
        if let Err(e) = file.commit() {
            for p in &done {
                let _ = fs::remove_file(p);
            }
            return Err(e);
        }
        done.push(path);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("formation-atomic-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("scratch folder");
        dir
    }

    #[test]
    fn a_failed_write_leaves_neither_the_file_nor_its_temporary() {
        let dir = scratch("fail");
        let path = dir.join("report.json");
        let e = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        })
        .expect_err("the body failed");
        let left: Vec<_> = fs::read_dir(&dir).expect("list").collect();
        let _ = fs::remove_dir_all(&dir);
        assert!(e.to_string().contains("report.json: disk full"), "{e}");
        assert!(left.is_empty(), "left {left:?}");
    }

    #[test]
    fn a_written_file_is_in_place_with_mode_0600_and_no_temporary() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("ok");
        let path = dir.join("trajectory.csv");
        let wrote = write_atomic(&path, |w| w.write_all(b"step\n"));
        let text = fs::read_to_string(&path);
        let mode = fs::metadata(&path).map(|m| m.permissions().mode() & 0o777);
        let tmp_left = temporary_name(&path).exists();
        let _ = fs::remove_dir_all(&dir);
        wrote.expect("written");
        assert_eq!(text.expect("read back"), "step\n");
        assert_eq!(mode.expect("mode"), 0o600);
        assert!(!tmp_left);
    }

    #[test]
    fn a_missing_folder_is_named_as_the_cause() {
        let dir = scratch("gone");
        let _ = fs::remove_dir_all(&dir);
        let e = write_atomic(&dir.join("supervision.json"), |w| w.write_all(b"{}"))
            .expect_err("no folder");
        assert!(
            e.to_string().contains(&format!(
                "the output folder {} no longer exists",
                dir.display()
            )),
            "{e}"
        );
    }

    #[test]
    fn a_link_planted_at_the_temporary_name_is_not_written_through() {
        let dir = scratch("link");
        let victim = dir.join("victim");
        fs::write(&victim, "precious").expect("victim");
        let path = dir.join("report.json");
        std::os::unix::fs::symlink(&victim, temporary_name(&path)).expect("symlink");
        let wrote = write_atomic(&path, |w| w.write_all(b"{}"));
        let (kept, report) = (fs::read_to_string(&victim), fs::read_to_string(&path));
        let _ = fs::remove_dir_all(&dir);
        wrote.expect("written");
        assert_eq!(kept.expect("victim"), "precious");
        assert_eq!(report.expect("report"), "{}");
    }

    #[test]
    fn staged_files_dropped_uncommitted_leave_nothing() {
        let dir = scratch("drop");
        let staged = stage(&dir.join("a.svg"), |w| w.write_all(b"<svg/>"));
        let had_tmp = temporary_name(&dir.join("a.svg")).exists();
        drop(staged);
        let left: Vec<_> = fs::read_dir(&dir).expect("list").collect();
        let _ = fs::remove_dir_all(&dir);
        assert!(had_tmp);
        assert!(left.is_empty(), "left {left:?}");
    }
}
