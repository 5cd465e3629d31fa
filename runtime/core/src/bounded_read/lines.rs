//! Reading a file line by line (a run's CSV), each line bounded and the whole file
//! too: a single huge line is refused after its bound, never held whole.

use super::open::{Opened, failed, open};
use super::{Bound, ReadError};
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Take};
use std::path::{Path, PathBuf};

/// The lines of a regular file, without their ends (`\n` or `\r\n`), as UTF-8 text
/// ([`BoundedLines::next_raw`]: as bytes, with their ends). The first error ends the
/// iteration.
pub struct BoundedLines {
    path: PathBuf,
    bound: Bound,
    reader: BufReader<Take<File>>,
    line: u64,
    ended: bool,
}

impl BoundedLines {
    /// Opens the regular file at `path` to read it line by line within `bound`.
    pub fn open(path: &Path, bound: Bound) -> Result<BoundedLines, ReadError> {
        let Opened { file, .. } = open(path, &bound)?;
        Ok(BoundedLines {
            path: path.to_path_buf(),
            bound,
            // One byte more than the bound, so that a file over it is told apart.
            reader: BufReader::new(file.take(bound.max_bytes.saturating_add(1))),
            line: 0,
            ended: false,
        })
    }

    /// Reads every line to the end, keeping none: whether the whole file is within
    /// its bounds (its number of lines if it is).
    pub fn scan(mut self) -> Result<u64, ReadError> {
        for line in &mut self {
            line?;
        }
        Ok(self.line)
    }

    /// The next line's bytes with its end (`None` at the end of the file), for a
    /// comparison byte for byte; the line must be within the bound all the same.
    pub fn next_raw(&mut self) -> Result<Option<Vec<u8>>, ReadError> {
        if self.ended {
            return Ok(None);
        }
        let next = self.read_raw();
        self.ended = !matches!(next, Ok(Some(_)));
        next
    }

    fn read_raw(&mut self) -> Result<Option<Vec<u8>>, ReadError> {
        let max = self.bound.max_line.unwrap_or(usize::MAX);
        let mut bytes = Vec::new();
        let read = (&mut self.reader)
            .take((max as u64).saturating_add(1))
            .read_until(b'\n', &mut bytes)
            .map_err(|e| failed(&self.path, &self.bound, e))?;
        if self.reader.get_ref().limit() == 0 {
            return Err(ReadError::Grew {
                path: self.path.clone(),
                what: self.bound.what,
                limit: self.bound.max_bytes,
            });
        }
        if read == 0 {
            return Ok(None);
        }
        self.line += 1;
        if bytes.last() != Some(&b'\n') && bytes.len() > max {
            return Err(ReadError::LineTooLong {
                path: self.path.clone(),
                what: self.bound.what,
                line: self.line,
                limit: max,
            });
        }
        Ok(Some(bytes))
    }

    /// The next line without its end, as text.
    fn next_line(&mut self) -> Result<Option<String>, ReadError> {
        let Some(mut bytes) = self.next_raw()? else {
            return Ok(None);
        };
        if bytes.last() == Some(&b'\n') {
            bytes.pop();
            if bytes.last() == Some(&b'\r') {
                bytes.pop();
            }
        }
        String::from_utf8(bytes).map(Some).map_err(|_| {
            self.ended = true;
            ReadError::NotUtf8 {
                path: self.path.clone(),
                what: self.bound.what,
                line: self.line,
            }
        })
    }
}

impl Iterator for BoundedLines {
    type Item = Result<String, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_line().transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(bytes: &[u8], bound: Bound) -> Result<Vec<String>, ReadError> {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("rows.csv");
        std::fs::write(&path, bytes).expect("write");
        BoundedLines::open(&path, bound)?.collect()
    }

    fn bound(max_bytes: u64, max_line: usize) -> Bound {
        Bound {
            what: "the test rows",
            max_bytes,
            max_line: Some(max_line),
        }
    }

    #[test]
    fn lines_come_without_their_ends_as_std_gives_them() {
        let text = b"a,b\r\nc,d\n\nlast";
        let got = lines(text, bound(100, 10)).expect("lines");
        let std: Vec<String> = std::str::from_utf8(text)
            .expect("utf-8")
            .lines()
            .map(str::to_string)
            .collect();
        assert_eq!(got, std);
    }

    #[test]
    fn a_line_at_its_bound_is_read_and_one_byte_longer_is_refused_with_its_number() {
        assert_eq!(
            lines(b"12345\nabcde", bound(100, 5)).expect("at the bound"),
            ["12345", "abcde"]
        );
        let e = lines(b"12345\n123456\n", bound(100, 5)).expect_err("a long line");
        assert!(
            matches!(
                e,
                ReadError::LineTooLong {
                    line: 2,
                    limit: 5,
                    ..
                }
            ),
            "{e}"
        );
        assert!(
            e.to_string().ends_with(
                "rows.csv:2: a line longer than the limit of 5 bytes for a line of the test rows"
            ),
            "{e}"
        );
        let e = lines(b"123456", bound(100, 5)).expect_err("a long last line");
        assert!(matches!(e, ReadError::LineTooLong { line: 1, .. }), "{e}");
    }

    #[test]
    fn a_file_over_its_bound_is_refused_before_a_line_is_read() {
        let e = lines(b"1\n2\n3\n", bound(5, 5)).expect_err("six bytes");
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    size: 6,
                    limit: 5,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(lines(b"1\n2\n3", bound(5, 5)).expect("five bytes").len(), 3);
    }

    #[test]
    fn a_line_that_is_not_utf8_is_named() {
        let e = lines(b"ok\n\xff\n", bound(100, 5)).expect_err("not UTF-8");
        assert!(matches!(e, ReadError::NotUtf8 { line: 2, .. }), "{e}");
    }

    #[test]
    fn scanning_counts_the_lines_or_says_the_first_problem() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("rows.csv");
        std::fs::write(&path, b"a\nb\nc\n").expect("write");
        let scanned = BoundedLines::open(&path, bound(100, 5)).and_then(BoundedLines::scan);
        assert_eq!(scanned.expect("scan"), 3);
        std::fs::write(&path, b"a\nbbbbbbb\nc\n").expect("write");
        let scanned = BoundedLines::open(&path, bound(100, 5)).and_then(BoundedLines::scan);
        assert!(matches!(
            scanned,
            Err(ReadError::LineTooLong { line: 2, .. })
        ));
        // /proc files report size 0 and hold more: read only to the bound.
        let proc = BoundedLines::open(Path::new("/proc/self/status"), bound(16, 1000));
        let scanned = proc.and_then(BoundedLines::scan);
        assert!(
            matches!(scanned, Err(ReadError::Grew { limit: 16, .. })),
            "{scanned:?}"
        );
    }
}
