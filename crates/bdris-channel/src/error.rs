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
