//! The Agreement checks section.

use crate::verdict::finding::Finding;
use std::fmt::Write;

/// The checks as a Markdown table.
pub fn markdown(checks: &[Finding]) -> String {
    let mut md = String::from("| check | verdict | numbers |\n|---|---|---|\n");
    for c in checks {
        let verdict = if c.passed() {
            "✅ passes"
        } else {
            "❌ fails"
        };
        let detail = c.detail.replace('\n', " ").replace('|', "\\|");
        let _ = writeln!(md, "| {} | {verdict} | {detail} |", c.statement);
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_marks_failures() {
        let md = markdown(&[
            Finding::new("agreement.a", "a", true).with_detail("x | y"),
            Finding::new("agreement.b", "b", false).with_detail("moved\nhere"),
        ]);
        assert!(md.contains("| a | ✅ passes | x \\| y |"), "{md}");
        assert!(md.contains("| b | ❌ fails | moved here |"), "{md}");
    }
}
