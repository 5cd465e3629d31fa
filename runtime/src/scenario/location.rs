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
}
