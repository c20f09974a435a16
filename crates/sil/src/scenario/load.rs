//! Reading a scenario: TOML → [`Scenario`] with the field path and line of any error,
//! then the range checks; the text is kept ([`Origin`]) so later checks can name lines.

use std::path::{Path, PathBuf};

use ndo_smc_plant::toml_source;

use super::{REFERENCE_TOML, Scenario, ScenarioError};

/// Where a scenario came from, so that a later check (the controllers' builders in
/// `plan`) can still name the file and the line. Never makes two scenarios different.
#[derive(Debug, Clone, Default)]
pub struct Origin {
    file: Option<PathBuf>,
    source: String,
}

impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Scenario {
    /// The embedded reference scenario (parsed and validated; cannot fail in a tested build).
    pub fn reference() -> Result<Self, ScenarioError> {
        Self::from_toml_str(REFERENCE_TOML)
    }

    /// Parses and validates a TOML scenario; errors carry the field path and line.
    pub fn from_toml_str(source: &str) -> Result<Self, ScenarioError> {
        let deserializer = toml::Deserializer::new(source);
        let scenario: Self = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let mut err = ScenarioError::new(
                if path == "." { String::new() } else { path },
                toml_source::message_of(source, &inner),
            );
            err.line = inner.span().map(|s| toml_source::line_of(source, s.start));
            err
        })?;
        let scenario = Self {
            origin: Origin {
                file: None,
                source: source.to_string(),
            },
            ..scenario
        };
        scenario.validate().map_err(|e| scenario.locate(e))?;
        Ok(scenario)
    }

    /// `e` with the file and the line of its path in the text this scenario was read from.
    pub fn locate(&self, mut e: ScenarioError) -> ScenarioError {
        if e.line.is_none() && !self.origin.source.is_empty() {
            e.line = toml_source::line_of_path(&self.origin.source, &e.path);
        }
        if e.file.is_none() {
            e.file.clone_from(&self.origin.file);
        }
        e
    }

    /// Reads, parses and validates a scenario file; errors name the file too.
    pub fn from_file(file: &Path) -> Result<Self, ScenarioError> {
        let with_file = |mut e: ScenarioError| {
            e.file = Some(file.to_path_buf());
            e
        };
        let source = std::fs::read_to_string(file)
            .map_err(|e| with_file(ScenarioError::new("", format!("cannot read: {e}"))))?;
        let mut scenario = Self::from_toml_str(&source).map_err(with_file)?;
        scenario.origin.file = Some(file.to_path_buf());
        Ok(scenario)
    }

    /// The folder a `csv` reference is read relative to: the scenario file's.
    pub fn base_dir(&self) -> Option<&Path> {
        self.origin.file.as_deref().and_then(Path::parent)
    }
}
