//! Table cells of report.md: one line, no column breaks.

/// `s` as the text of a GFM table cell: every `|` escaped (also inside code spans, where
/// GFM splits cells too) and line breaks turned into spaces.
pub fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

#[cfg(test)]
mod tests {
    use super::cell;

    #[test]
    fn pipes_are_escaped_and_lines_joined() {
        assert_eq!(cell("|s| < Φ\nfor 1 s"), "\\|s\\| < Φ for 1 s");
        assert_eq!(cell("plain"), "plain");
    }
}
