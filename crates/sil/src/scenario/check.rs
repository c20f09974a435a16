//! The range checks' shared pieces: an error at a field path, and the finite check
//! every other check starts with.

use super::ScenarioError;

/// A range check's result: `Err` names the field.
pub(super) type Check = Result<(), ScenarioError>;

/// An error at field `path`.
pub(super) fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(path, message)
}

/// `v` is neither NaN nor infinite.
pub(super) fn finite(path: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(err(path, "must be a finite number"))
    }
}
