//! A place in a text file, for messages.

/// A 1-based line and column in a text file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text` (the end of the text past it, the character's
    /// start inside a multi-byte character).
    pub fn of_offset(text: &str, offset: usize) -> Self {
        let mut end = offset.min(text.len());
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let before = &text[..end];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Self {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_count_characters_from_one() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(
            Location::of_offset(text, 0),
            Location { line: 1, column: 1 }
        );
        // "é" is two bytes: the byte after it is the fourth character of line 2.
        let at = text.find(" = 2").unwrap();
        assert_eq!(
            Location::of_offset(text, at),
            Location { line: 2, column: 3 }
        );
        // Inside the two bytes of "é": its start.
        let inside = text.find('é').unwrap() + 1;
        assert_eq!(
            Location::of_offset(text, inside),
            Location { line: 2, column: 2 }
        );
        assert_eq!(Location::of_offset(text, 10_000).line, 3);
        assert_eq!(Location { line: 4, column: 7 }.to_string(), "4:7");
    }
}
