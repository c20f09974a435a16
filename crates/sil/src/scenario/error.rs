//! The error a scenario field is rejected with: its path, line and file.

use std::fmt;
use std::path::PathBuf;

/// A scenario field that was rejected: which one, where, and why.
///
/// Displays as `file: path (line N): message`; the parts that are unknown are left out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioError {
    /// The scenario file, when it came from one.
    pub file: Option<PathBuf>,
    /// Dotted field path with `[i]` for list items, e.g. `plant.terrain.regions[0].mu_rr`.
    pub path: String,
    /// 1-based line in the TOML source, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ScenarioError {
    /// An error at `path` with no file or line yet.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: None,
            path: path.into(),
            line: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        let path = if self.path.is_empty() {
            "(document)"
        } else {
            &self.path
        };
        match self.line {
            Some(line) => write!(f, "{path} (line {line}): {}", self.message),
            None => write!(f, "{path}: {}", self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}
