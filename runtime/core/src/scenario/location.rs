//! Byte offsets in a scenario file turned into 1-based line and column numbers.

use std::fmt;

/// A 1-based line and column (columns count characters, not bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

impl Position {
    /// The position of byte `offset` of `text`.
    ///
    /// Total for every input: an offset past the end is clamped to the end and
    /// an offset inside a multi-byte character counts as that character.
    pub fn of_offset(text: &str, offset: usize) -> Position {
        let bytes = text.as_bytes();
        let before = &bytes[..offset.min(bytes.len())];
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |nl| nl + 1);
        let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
        // Count characters by their first byte (anything but a UTF-8 continuation byte).
        let column = 1 + before[line_start..]
            .iter()
            .filter(|&&b| b & 0xC0 != 0x80)
            .count();
        Position { line, column }
    }
}

/// Positions of many offsets in one text, without rescanning it for each.
pub(crate) struct LineIndex<'t> {
    text: &'t str,
    /// Byte offset of the start of every line.
    starts: Vec<usize>,
}

impl<'t> LineIndex<'t> {
    pub(crate) fn new(text: &'t str) -> Self {
        let starts = std::iter::once(0)
            .chain(
                text.bytes()
                    .enumerate()
                    .filter(|&(_, b)| b == b'\n')
                    .map(|(i, _)| i + 1),
            )
            .collect();
        LineIndex { text, starts }
    }

    /// The same as [`Position::of_offset`].
    pub(crate) fn position(&self, offset: usize) -> Position {
        let bytes = self.text.as_bytes();
        let offset = offset.min(bytes.len());
        // The last line starting at or before `offset` (line 0 starts at 0, so >= 1 match).
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts.get(line - 1).copied().unwrap_or(0);
        let column = 1 + bytes
            .get(start..offset)
            .unwrap_or_default()
            .iter()
            .filter(|&&b| b & 0xC0 != 0x80)
            .count();
        Position { line, column }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_are_one_based() {
        let text = "a = 1\nbb = 2\n\u{e9}x = 3";
        assert_eq!(
            Position::of_offset(text, 0),
            Position { line: 1, column: 1 }
        );
        assert_eq!(
            Position::of_offset(text, 4),
            Position { line: 1, column: 5 }
        );
        assert_eq!(
            Position::of_offset(text, 6),
            Position { line: 2, column: 1 }
        );
        assert_eq!(
            Position::of_offset(text, 11),
            Position { line: 2, column: 6 }
        );
        // `é` is two bytes but one column.
        assert_eq!(
            Position::of_offset(text, 15),
            Position { line: 3, column: 2 }
        );
        assert_eq!(
            Position::of_offset(text, 1000),
            Position { line: 3, column: 7 }
        );
        assert_eq!(Position::of_offset("", 3), Position { line: 1, column: 1 });
    }

    #[test]
    fn the_index_agrees_with_the_scan() {
        for text in [
            "",
            "\n",
            "a\n\nb\u{e9}c\n",
            "x = 1\ny = \"\u{e9}\u{e9}\"\n\nz",
        ] {
            let index = LineIndex::new(text);
            for offset in 0..text.len() + 3 {
                assert_eq!(
                    index.position(offset),
                    Position::of_offset(text, offset),
                    "{text:?} {offset}"
                );
            }
        }
    }
}
