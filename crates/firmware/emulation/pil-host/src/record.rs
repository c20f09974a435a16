//! `--record FILE`: the fault cases of a check (`flood`, `watchdog`) as a JSON record
//! for the SIL report (`ndo_smc_sil::verdict::firmware`, format in docs/sil.md). Written
//! whether the check passed or not: a case the check did not get to fails with the
//! reason.

use crate::board::Board;
use ndo_smc_sil::verdict::firmware::{FORMAT, FaultCase, FaultRecord, write_record};
use std::path::Path;

/// Longest response kept from an error message (QEMU output can be long) \[chars\].
const BRIEF_CHARS: usize = 300;

/// The first line of `text`, at most [`BRIEF_CHARS`] characters.
pub fn brief(text: &str) -> String {
    let line = text
        .lines()
        .next()
        .unwrap_or_default()
        .trim_end_matches(':');
    if line.chars().count() > BRIEF_CHARS {
        format!("{}…", line.chars().take(BRIEF_CHARS).collect::<String>())
    } else {
        line.to_owned()
    }
}

/// The cases of one check, each set once its verdict is known.
pub struct Cases {
    cases: Vec<(FaultCase, bool)>,
}

impl Cases {
    /// The check's cases, in order: `(name, injected, criterion)`; none set yet.
    pub fn new(specs: Vec<(&str, String, String)>) -> Self {
        let cases = specs
            .into_iter()
            .map(|(name, injected, criterion)| {
                let case = FaultCase {
                    name: name.to_owned(),
                    injected,
                    response: String::new(),
                    criterion,
                    pass: false,
                };
                (case, false)
            })
            .collect();
        Self { cases }
    }

    /// Sets the response and verdict of case `name`.
    pub fn set(&mut self, name: &str, response: String, pass: bool) {
        if let Some((c, set)) = self.cases.iter_mut().find(|(c, _)| c.name == name) {
            c.response = response;
            c.pass = pass;
            *set = true;
        }
    }

    /// The record; a case never set fails with the check's error.
    fn into_record(self, check: &str, board: Board, outcome: &Result<(), String>) -> FaultRecord {
        let reason = match outcome {
            Ok(()) => "not reached".to_owned(),
            Err(e) => format!("not reached: {}", brief(e)),
        };
        let args: Vec<String> = std::env::args().skip(1).collect();
        FaultRecord {
            format: FORMAT,
            command: format!("ndo-smc-pil-host {}", args.join(" ")),
            check: check.to_owned(),
            board: board.to_string(),
            cases: self
                .cases
                .into_iter()
                .map(|(c, set)| {
                    if set {
                        c
                    } else {
                        FaultCase {
                            response: reason.clone(),
                            pass: false,
                            ..c
                        }
                    }
                })
                .collect(),
        }
    }
}

/// Writes the record to `path` (if given) and returns the check's outcome; a failed
/// write is an error too.
pub fn finish(
    path: Option<&Path>,
    check: &str,
    board: Board,
    cases: Cases,
    outcome: Result<(), String>,
) -> Result<(), String> {
    let Some(path) = path else { return outcome };
    let written = write_record(path, &cases.into_record(check, board, &outcome))
        .map_err(|e| format!("--record: {e}"));
    match (outcome, written) {
        (Ok(()), w) => w,
        (Err(e), Ok(())) => Err(e),
        (Err(e), Err(w)) => Err(format!("{e}\n{w}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cases() -> Cases {
        Cases::new(vec![
            ("a", "x".into(), "ca".into()),
            ("b", "y".into(), "cb".into()),
        ])
    }

    #[test]
    fn an_unset_case_fails_with_the_checks_error() {
        let mut c = cases();
        c.set("a", "fine".into(), true);
        let r = c.into_record(
            "flood",
            Board::Microbit,
            &Err("run failed:\nQEMU said".into()),
        );
        assert_eq!((r.format, r.board.as_str()), (1, "microbit"));
        assert_eq!(
            (r.cases[0].response.as_str(), r.cases[0].pass),
            ("fine", true)
        );
        assert_eq!(
            (r.cases[1].response.as_str(), r.cases[1].pass),
            ("not reached: run failed", false)
        );
        assert_eq!(r.cases[1].criterion, "cb");
    }

    #[test]
    fn the_record_is_written_on_failure_and_the_failure_kept() {
        let dir = std::env::temp_dir().join(format!("pil-host-record-{}", std::process::id()));
        let path = dir.join("flood-microbit.json");
        let out = finish(
            Some(&path),
            "flood",
            Board::Microbit,
            cases(),
            Err("boom".into()),
        );
        assert_eq!(out, Err("boom".into()));
        let r = ndo_smc_sil::verdict::firmware::read_record(&path).unwrap();
        assert_eq!(r.cases.len(), 2);
        assert!(r.cases.iter().all(|c| !c.pass));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn brief_keeps_one_bounded_line() {
        assert_eq!(brief("first:\nsecond"), "first");
        assert_eq!(brief(&"z".repeat(400)).chars().count(), BRIEF_CHARS + 1);
    }
}
