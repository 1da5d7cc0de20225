//! The library's error type: every failure names where it happened and what was expected.

use std::fmt;

/// Where in an input a problem was found: file, line (1-based, header = line 1), column or key.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Location {
    /// File name as the user gave it (`-` or `<stdin>` for standard input).
    pub file: Option<String>,
    /// 1-based line number in the file.
    pub line: Option<u64>,
    /// Column name of a table, or JSON key path of a document.
    pub field: Option<String>,
}

impl Location {
    /// A location naming only a file.
    pub fn file(file: impl Into<String>) -> Self {
        Location {
            file: Some(file.into()),
            ..Default::default()
        }
    }

    /// The same location with a line number.
    pub fn at_line(mut self, line: u64) -> Self {
        self.line = Some(line);
        self
    }

    /// The same location with a column name or key path.
    pub fn at_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if let Some(file) = &self.file {
            parts.push(file.clone());
        }
        if let Some(line) = self.line {
            parts.push(format!("line {line}"));
        }
        if let Some(field) = &self.field {
            parts.push(format!("'{}'", clip(field)));
        }
        write!(f, "{}", parts.join(", "))
    }
}

/// The longest text of a cell, header or key quoted in a message, in characters.
pub const QUOTED_CHARS: usize = 100;

/// `text` as quoted in a message: whole up to [`QUOTED_CHARS`] characters, else its start and
/// how long it is.
pub fn clip(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => text.into(),
        Some((end, _)) => format!("{}... ({} bytes)", &text[..end], text.len()).into(),
    }
}

/// Names joined by commas as [`clip`] quotes the joined text, without building the whole of
/// it (a header row can be megabytes long).
pub fn clip_list(names: &[String]) -> String {
    let mut text = String::new();
    let mut chars = 0;
    for (i, name) in names.iter().enumerate() {
        for c in (i > 0).then_some(',').into_iter().chain(name.chars()) {
            if chars == QUOTED_CHARS {
                let bytes = names.iter().map(String::len).sum::<usize>() + names.len() - 1;
                return format!("{text}... ({bytes} bytes)");
            }
            text.push(c);
            chars += 1;
        }
    }
    text
}

/// Errors of the library. `Input` and `Geometry` are the user's data; `Io` is the system.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input data: a malformed table or document, a value out of range.
    #[error("{location}: {message}")]
    Input {
        /// Where the problem is.
        location: Location,
        /// What was found and what was expected.
        message: String,
    },
    /// Input that is well-formed but geometrically degenerate for the asked computation.
    #[error("{0}")]
    Geometry(String),
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file being read or written.
        path: String,
        /// The operating-system error (in the message, so not also a `source()`).
        error: std::io::Error,
    },
}

impl Error {
    /// A bad-input error at `location`.
    pub fn input(location: Location, message: impl Into<String>) -> Self {
        Error::Input {
            location,
            message: message.into(),
        }
    }

    /// A degenerate-geometry error.
    pub fn geometry(message: impl Into<String>) -> Self {
        Error::Geometry(message.into())
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            error: source,
        }
    }

    /// True when this is a closed pipe on output (`| head`), which ends a run quietly.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { error, .. } if error.kind() == std::io::ErrorKind::BrokenPipe)
    }
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;
