//! The reader's typed error.

use std::fmt;

/// A position in the XML text: 1-based line and column (column counted in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

impl Position {
    /// The line/column of a byte offset into `text` (clamped to the text's end).
    pub fn of_offset(text: &str, offset: usize) -> Position {
        let end = (0..=offset.min(text.len())).rfind(|&end| text.is_char_boundary(end));
        let before = &text[..end.unwrap_or(0)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let column = before[line_start..].chars().count() + 1;
        Position { line, column }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Why a modelDescription could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The bytes are not UTF-8 text.
    #[error("modelDescription is not valid UTF-8: {message}")]
    Encoding { message: String },

    /// The text is not well-formed XML.
    #[error("malformed XML at {position}: {message}")]
    Xml { position: Position, message: String },

    /// The root element is not `fmiModelDescription`.
    #[error("root element is <{found}> at {position}, expected <fmiModelDescription>")]
    WrongRoot { found: String, position: Position },

    /// A required child element is missing.
    #[error("{element} at {position} lacks the required child element {child}")]
    MissingElement {
        element: String,
        child: &'static str,
        position: Position,
    },

    /// A required attribute is missing.
    #[error("{element} at {position} lacks the required attribute \"{attribute}\"")]
    MissingAttribute {
        element: String,
        attribute: &'static str,
        position: Position,
    },

    /// An attribute's value cannot be interpreted (bad number, bad boolean, unknown enum value).
    #[error("{element} at {position}: attribute {attribute}=\"{value}\" is invalid: expected {expected}")]
    InvalidAttribute {
        element: String,
        attribute: &'static str,
        value: String,
        expected: String,
        position: Position,
    },
}
