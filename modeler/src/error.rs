//! Errors of the model loader, pointing at `file:line:column`.

use std::fmt;

/// A model file that cannot be turned into dynamics: where (file, 1-based line and column,
/// column counted in characters) and what was expected there.
///
/// `Display` prints `file:line:column: message`, the form compilers use, so editors and
/// `cargo build` output link straight to the place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )
    }
}

impl std::error::Error for ModelError {}

/// The text of a model file with its display name, for turning byte offsets into positions.
#[derive(Debug, Clone)]
pub struct Source<'a> {
    pub name: &'a str,
    pub text: &'a str,
}

impl Source<'_> {
    /// An error at byte `offset` of the file (clamped to the text).
    pub fn error(&self, offset: usize, message: impl Into<String>) -> ModelError {
        let (line, column) = line_column(self.text, offset);
        ModelError {
            file: self.name.to_string(),
            line,
            column,
            message: message.into(),
        }
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_become_one_based_positions() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 4), (1, 5));
        assert_eq!(line_column(text, 6), (2, 1));
        // `=` after a two-byte character is the fourth character of line 2.
        assert_eq!(line_column(text, 10), (2, 4));
        assert_eq!(line_column(text, 1000), (3, 1));
        let e = Source {
            name: "m.toml",
            text,
        }
        .error(6, "expected x");
        assert_eq!(e.to_string(), "m.toml:2:1: expected x");
    }
}
