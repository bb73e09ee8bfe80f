use thiserror::Error;

/// Everything that can go wrong when building scenarios or reading instance files.
///
/// Every variant names the offending field (a dotted path such as `links.bs_ris.exponent`
/// or `h_r[2]`), so a user can find the mistake without reading code.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ChannelError {
    /// A value is out of its allowed range, not finite, or inconsistent with another.
    #[error("{field}: {reason}")]
    InvalidField {
        /// Dotted path of the field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A vector or matrix has the wrong number of entries.
    #[error("{field}: expected {expected} entries, found {found}")]
    Dimension {
        /// Path of the field, with the row index where it applies (`h_r[2]`).
        field: String,
        /// Expected number of entries.
        expected: usize,
        /// Number found.
        found: usize,
    },
    /// A file could not be parsed (syntax, missing or unknown field, wrong type).
    #[error("{what}: {message}")]
    Parse {
        /// What was being parsed (file name or "scenario TOML").
        what: String,
        /// The parser's message, which names the field where it can.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl ChannelError {
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ChannelError::InvalidField {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// A message for a person: every run of more than [`CLIP_WORD`] characters without
/// whitespace (an echoed key, value or path of a careless input: a 100 000-character key
/// made a 200 kB message) keeps its first 100 and last 40 characters around the number
/// left out. Shorter words, and so ordinary paths, field names and numbers, are kept.
///
/// ```
/// let key = "k".repeat(100_000);
/// let m = bdris_channel::clip_long_words(&format!("unknown field `{key}`"));
/// assert!(m.len() < 200 && m.starts_with("unknown field `kkk") && m.ends_with("kk`"));
/// assert!(m.contains("(99862 characters left out)"));
/// assert_eq!(bdris_channel::clip_long_words("p_max_dbm: must be finite"), "p_max_dbm: must be finite");
/// ```
pub fn clip_long_words(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4096));
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        let n = word.chars().count();
        if n > CLIP_WORD {
            let head: String = word.chars().take(100).collect();
            let tail: String = word.chars().skip(n - 40).collect();
            out.push_str(&format!("{head}…({} characters left out)…{tail}", n - 140));
        } else {
            out.push_str(word);
        }
        word.clear();
    };
    for c in message.chars() {
        if c.is_whitespace() {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// The longest word [`clip_long_words`] keeps whole: longer than any path or name a
/// person writes by hand.
pub const CLIP_WORD: usize = 300;

/// A number for a message: as written for ordinary magnitudes, in scientific notation
/// beyond (a plain `{}` prints 1e300 with 300 digits).
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks that `x` is finite.
pub(crate) fn finite(field: &str, x: f64) -> Result<f64, ChannelError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ChannelError::invalid(
            field,
            format!("must be finite, got {}", num(x)),
        ))
    }
}

/// Checks that `x` is finite and > 0.
pub(crate) fn positive(field: &str, x: f64) -> Result<f64, ChannelError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ChannelError::invalid(
            field,
            format!("must be > 0, got {}", num(x)),
        ))
    }
}

/// Checks that `x` is finite and ≥ 0.
pub(crate) fn non_negative(field: &str, x: f64) -> Result<f64, ChannelError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(ChannelError::invalid(
            field,
            format!("must be ≥ 0, got {}", num(x)),
        ))
    }
}

/// "field.path: message" from a path-tracking deserializer error.
pub(crate) fn describe_path_error(e: &serde_path_to_error::Error<serde_json::Error>) -> String {
    let path = e.path().to_string();
    if path == "." || path.is_empty() {
        e.inner().to_string()
    } else {
        format!("{path}: {}", e.inner())
    }
}
