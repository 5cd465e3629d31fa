//! Reading a file whole (a scenario, a JSON record) or its end (a log), bounded, into
//! memory allocated fallibly.

use super::open::{Opened, failed, open};
use super::{Bound, ReadError};
use std::io::{ErrorKind, Read, Seek, SeekFrom};
use std::path::Path;

/// Bytes read per call, copied into the buffer reserved for them.
const CHUNK: usize = 16 * 1024;

/// The bytes of the regular file at `path`, at most `bound.max_bytes` of them.
pub fn read_bytes(path: &Path, bound: &Bound) -> Result<Vec<u8>, ReadError> {
    let Opened { file, size } = open(path, bound)?;
    let mut bytes = Vec::new();
    // One byte more than the size, so that the end is seen without growing.
    reserve(&mut bytes, size.saturating_add(1), path, bound)?;
    // One byte more than the bound, so that a file over it is told from one at it.
    let limit = bound.max_bytes.saturating_add(1);
    read_into(file.take(limit), &mut bytes, path, bound)?;
    if bytes.len() as u64 > bound.max_bytes {
        return Err(ReadError::Grew {
            path: path.to_path_buf(),
            what: bound.what,
            limit: bound.max_bytes,
        });
    }
    Ok(bytes)
}

/// The text of the regular file at `path` (see [`read_bytes`]), which must be UTF-8.
pub fn read_string(path: &Path, bound: &Bound) -> Result<String, ReadError> {
    String::from_utf8(read_bytes(path, bound)?).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        ReadError::NotUtf8 {
            path: path.to_path_buf(),
            what: bound.what,
            line: 1 + valid.iter().filter(|&&b| b == b'\n').count() as u64,
        }
    })
}

/// The last `tail` bytes of the regular file at `path` (all of a shorter one),
/// whatever its size: for a log, which may be long.
pub fn read_tail(path: &Path, what: &'static str, tail: u64) -> Result<Vec<u8>, ReadError> {
    let bound = Bound::whole(what, u64::MAX);
    let Opened { mut file, size } = open(path, &bound)?;
    let from = size.saturating_sub(tail);
    file.seek(SeekFrom::Start(from))
        .map_err(|e| failed(path, &bound, e))?;
    let mut bytes = Vec::new();
    reserve(&mut bytes, size - from, path, &bound)?;
    read_into(file.take(tail), &mut bytes, path, &bound)?;
    Ok(bytes)
}

/// Reads `from` to its end into `buf`, growing it fallibly.
fn read_into(
    mut from: impl Read,
    buf: &mut Vec<u8>,
    path: &Path,
    bound: &Bound,
) -> Result<(), ReadError> {
    let mut chunk = [0u8; CHUNK];
    loop {
        let n = match from.read(&mut chunk) {
            Ok(0) => return Ok(()),
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) => return Err(failed(path, bound, e)),
        };
        reserve(buf, n as u64, path, bound)?;
        buf.extend_from_slice(&chunk[..n]);
    }
}

/// Room for `additional` more bytes in `buf`, or [`ReadError::OutOfMemory`].
fn reserve(
    buf: &mut Vec<u8>,
    additional: u64,
    path: &Path,
    bound: &Bound,
) -> Result<(), ReadError> {
    let bytes = (buf.len() as u64).saturating_add(additional);
    let out_of_memory = || ReadError::OutOfMemory {
        path: path.to_path_buf(),
        what: bound.what,
        bytes,
    };
    let n = usize::try_from(additional).map_err(|_| out_of_memory())?;
    buf.try_reserve(n).map_err(|_| out_of_memory())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::failure::{Failure, FailureKind};

    fn file(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("write");
        path
    }

    #[test]
    fn a_file_at_the_bound_is_read_and_one_byte_more_is_refused_by_its_size() {
        let dir = tempfile::tempdir().expect("dir");
        let path = file(&dir, "ten", b"0123456789");
        let at = read_bytes(&path, &Bound::whole("the test file", 10)).expect("at the bound");
        assert_eq!(at, b"0123456789");
        let e = read_bytes(&path, &Bound::whole("the test file", 9)).expect_err("over");
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    size: 10,
                    limit: 9,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(
            e.to_string(),
            format!(
                "{}: 10 bytes, larger than the limit of 9 bytes for the test file",
                path.display()
            )
        );
        assert_eq!(e.kind(), FailureKind::BadInput);
    }

    #[test]
    fn devices_directories_fifos_and_symlink_loops_are_refused_at_once() {
        let dir = tempfile::tempdir().expect("dir");
        let bound = Bound::whole("the test file", 1 << 20);
        let e = read_bytes(Path::new("/dev/zero"), &bound).expect_err("/dev/zero");
        assert!(
            e.to_string()
                .contains("not a regular file (a character device)"),
            "{e}"
        );
        let e = read_bytes(dir.path(), &bound).expect_err("a directory");
        assert!(
            e.to_string().contains("not a regular file (a directory)"),
            "{e}"
        );
        let fifo = dir.path().join("fifo");
        rustix::fs::mknodat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::RUSR | rustix::fs::Mode::WUSR,
            0,
        )
        .expect("mkfifo");
        let e = read_bytes(&fifo, &bound).expect_err("a FIFO without a writer");
        assert!(e.to_string().contains("not a regular file (a FIFO)"), "{e}");
        let looped = dir.path().join("loop");
        std::os::unix::fs::symlink(&looped, &looped).expect("symlink");
        let e = read_bytes(&looped, &bound).expect_err("a loop");
        assert!(matches!(e, ReadError::SymlinkLoop { .. }), "{e}");
        assert!(e.to_string().contains("a loop of symbolic links"), "{e}");
        let e = read_bytes(&dir.path().join("none"), &bound).expect_err("missing");
        assert!(e.to_string().contains("cannot read the test file"), "{e}");
        // An ordinary symbolic link is followed.
        let target = file(&dir, "target", b"x");
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&target, &link).expect("symlink");
        assert_eq!(read_bytes(&link, &bound).expect("followed"), b"x");
    }

    #[test]
    fn a_file_whose_size_says_nothing_is_read_only_to_its_bound() {
        // /proc files report size 0 and hold more.
        let bound = Bound::whole("the test file", 16);
        let e = read_bytes(Path::new("/proc/self/status"), &bound).expect_err("grew");
        assert!(matches!(e, ReadError::Grew { limit: 16, .. }), "{e}");
    }

    #[test]
    fn text_must_be_utf8_and_the_line_is_named() {
        let dir = tempfile::tempdir().expect("dir");
        let path = file(&dir, "latin1", b"one\ntwo caf\xe9\n");
        let e = read_string(&path, &Bound::whole("the test file", 100)).expect_err("latin-1");
        assert_eq!(
            e.to_string(),
            format!(
                "{}:2: the test file is not valid UTF-8 text",
                path.display()
            )
        );
    }

    #[test]
    fn the_tail_of_a_long_file_is_its_last_bytes() {
        let dir = tempfile::tempdir().expect("dir");
        let path = file(&dir, "log", b"first line\nlast line\n");
        assert_eq!(read_tail(&path, "the log", 9).expect("tail"), b"ast line\n");
        assert_eq!(read_tail(&path, "the log", 1000).expect("all").len(), 21);
        let e = read_tail(Path::new("/dev/zero"), "the log", 10).expect_err("device");
        assert!(e.to_string().contains("a character device"), "{e}");
    }

    #[test]
    fn memory_that_cannot_be_had_is_a_runtime_failure_not_an_abort() {
        let mut buf = vec![0u8; 8];
        let bound = Bound::whole("the test file", u64::MAX);
        let e = reserve(&mut buf, u64::MAX, Path::new("big"), &bound).expect_err("too much");
        assert!(
            matches!(
                e,
                ReadError::OutOfMemory {
                    bytes: u64::MAX,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(e.kind(), FailureKind::Runtime);
        assert!(e.to_string().starts_with("big: cannot allocate"), "{e}");
    }
}
