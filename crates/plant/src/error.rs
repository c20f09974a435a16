//! The configuration error type and the checks that produce it.

use std::fmt;

/// A rejected configuration value: which field, where in the file, and why.
///
/// `Display` reads `robot.mass (line 3): must be > 0`, or `robot.mass: must be > 0`
/// when the value did not come from a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// Dotted field path, with `[i]` for list items, e.g. `terrain.regions[1].mu_rr`.
    pub path: String,
    /// 1-based line in the TOML source, when the configuration came from text.
    pub line: Option<usize>,
    /// What is wrong with the value.
    pub message: String,
}

impl ConfigError {
    /// An error at `path` with no source line.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            line: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{} (line {line}): {}", self.path, self.message),
            None => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Joins a parent path and a field name.
pub(crate) fn join(parent: &str, field: &str) -> String {
    if parent.is_empty() {
        field.to_owned()
    } else {
        format!("{parent}.{field}")
    }
}

/// Rejects NaN and infinities.
pub(crate) fn finite(path: &str, field: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(
            join(path, field),
            "must be a finite number",
        ))
    }
}

/// Requires a finite value strictly greater than zero.
pub(crate) fn positive(path: &str, field: &str, value: f64) -> Result<(), ConfigError> {
    finite(path, field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(join(path, field), "must be > 0"))
    }
}

/// Requires a finite value greater than or equal to zero.
pub(crate) fn non_negative(path: &str, field: &str, value: f64) -> Result<(), ConfigError> {
    finite(path, field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(join(path, field), "must be >= 0"))
    }
}

/// Requires a region index that names one of `count` regions.
pub(crate) fn region_index(path: &str, index: usize, count: usize) -> Result<(), ConfigError> {
    if index < count {
        Ok(())
    } else {
        Err(ConfigError::new(
            path,
            format!("region index {index} out of range: {count} regions are defined"),
        ))
    }
}
