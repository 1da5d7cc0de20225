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

/// The longest message [`one_line`] gives whole, in characters; a longer one keeps its start
/// and its end.
pub const MESSAGE_CHARS: usize = 1000;

/// `message` as it is shown to a user: on one line, every value in it quoted at most as
/// [`clip`] quotes it, whatever built the message. A quoted span (`'...'`, opened by a quote
/// after a character that is not a letter or digit, closed by one before such a character)
/// or a word (between blanks, without trailing punctuation) longer than [`QUOTED_CHARS`]
/// keeps its start and its length; control characters (a newline in a quoted cell) are
/// written as escapes (`\n`); a message still longer than [`MESSAGE_CHARS`] keeps its start
/// and its end around the count of characters left out.
pub fn one_line(message: &str) -> String {
    // ASCII bytes never occur inside a UTF-8 sequence, so the byte scan cuts on characters;
    // non-ASCII bytes count as letters.
    let b = message.as_bytes();
    let letter = |i: usize| b[i].is_ascii_alphanumeric() || b[i] >= 0x80;
    let mut out = String::with_capacity(message.len().min(4 * MESSAGE_CHARS));
    // past a quote that found no closing one, no later quote finds one either
    let mut unclosed = false;
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'\'' && !unclosed && (i == 0 || !letter(i - 1)) {
            let close =
                (i + 1..b.len()).find(|&j| b[j] == b'\'' && (j + 1 == b.len() || !letter(j + 1)));
            match close {
                Some(j) => {
                    out.push('\'');
                    out.push_str(&cut(&message[i + 1..j]));
                    out.push('\'');
                    i = j + 1;
                    continue;
                }
                None => unclosed = true,
            }
        }
        if b[i].is_ascii_whitespace() {
            out.push(b[i] as char);
            i += 1;
            continue;
        }
        // a word: up to a blank or a quote that may open a span
        let start = i;
        i += 1;
        while i < b.len()
            && !b[i].is_ascii_whitespace()
            && !(b[i] == b'\'' && !unclosed && !letter(i - 1))
        {
            i += 1;
        }
        let word = &message[start..i];
        let core = word.trim_end_matches([':', ',', ';', '.', ')', ']']);
        out.push_str(&cut(core));
        out.push_str(&word[core.len()..]);
    }
    let total = out.chars().count();
    if total > MESSAGE_CHARS {
        let (head, tail) = (MESSAGE_CHARS * 6 / 10, MESSAGE_CHARS * 3 / 10);
        let start: String = out.chars().take(head).collect();
        let end: String = out.chars().skip(total - tail).collect();
        out = format!(
            "{start} ... ({} characters left out) ... {end}",
            total - head - tail
        );
    }
    if out.chars().any(char::is_control) {
        out = out
            .chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect();
    }
    out
}

/// `text` cut as [`clip`] cuts it, unless it is already (its start and its length).
fn cut(text: &str) -> std::borrow::Cow<'_, str> {
    let already = text
        .strip_suffix(" bytes)")
        .and_then(|t| t.rsplit_once("... ("))
        .is_some_and(|(start, n)| {
            !n.is_empty()
                && n.bytes().all(|c| c.is_ascii_digit())
                && start.chars().count() <= QUOTED_CHARS
        });
    if already { text.into() } else { clip(text) }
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
    /// A mistake on the command line found by the library (an output that is one of the
    /// inputs): exit status 2, as for the other usage errors.
    #[error("{location}: {message}")]
    Usage {
        /// The argument at fault.
        location: Location,
        /// What is wrong with it.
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

    /// A command-line mistake about `location`.
    pub fn usage(location: Location, message: impl Into<String>) -> Self {
        Error::Usage {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_keeps_short_messages() {
        let m = "data/x.csv, line 2, 'leg1.b2_m': the model's joint 'b2' doesn't take 'x y'";
        assert_eq!(one_line(m), m);
    }

    #[test]
    fn one_line_cuts_long_values() {
        let long = "x".repeat(500);
        let m = one_line(&format!("unknown leg '{long}' (legs are: leg1)"));
        assert_eq!(
            m,
            format!(
                "unknown leg '{}... (500 bytes)' (legs are: leg1)",
                &long[..100]
            )
        );
        let spaced = "a b ".repeat(100);
        let m = one_line(&format!("found '{spaced}' here"));
        assert!(m.ends_with("... (400 bytes)' here"), "{m}");
        // a value already cut keeps the length it gives
        assert_eq!(
            one_line(&format!("found '{}'", clip(&long))),
            format!("found '{}'", clip(&long))
        );
        let m = one_line(&format!("{long}: No such file"));
        assert_eq!(m, format!("{}... (500 bytes): No such file", &long[..100]));
        let m = one_line(&"ab, ".repeat(100_000));
        assert!(m.chars().count() < MESSAGE_CHARS + 50, "{m}");
        assert!(m.contains("characters left out"));
    }

    #[test]
    fn one_line_escapes_control_characters() {
        assert_eq!(one_line("found '1\n2'\r"), "found '1\\n2'\\r");
    }

    #[test]
    fn one_line_survives_unclosed_and_many_quotes() {
        let m = one_line(&" 'a".repeat(100_000));
        assert!(m.len() < 2 * MESSAGE_CHARS);
        assert_eq!(one_line("it's 'open"), "it's 'open");
        assert_eq!(one_line("'"), "'");
        assert_eq!(one_line("é'ü'"), "é'ü'");
    }
}
