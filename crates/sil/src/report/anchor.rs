//! GitHub-style heading anchors, so that report.md can link to its own sections.

use std::collections::HashMap;

/// The anchor GitHub gives a heading whose text (inline code as its content) is `text`:
/// lower case, every character but letters, digits, `-`, `_` and spaces dropped, spaces
/// turned into `-` (the rule of `github-slugger`).
pub fn slug(text: &str) -> String {
    text.chars()
        .flat_map(char::to_lowercase)
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a document's headings in order: a repeated slug gets `-1`, `-2`, …,
/// as GitHub numbers them.
#[derive(Debug, Default)]
pub struct Anchors {
    seen: HashMap<String, usize>,
}

impl Anchors {
    /// The anchor of the next heading, `text`.
    pub fn next(&mut self, text: &str) -> String {
        let base = slug(text);
        let n = self.seen.entry(base.clone()).or_insert(0);
        let anchor = if *n == 0 { base } else { format!("{base}-{n}") };
        *n += 1;
        anchor
    }
}

/// Every ATX heading of a Markdown document (`#` … `######` at a line's start, outside
/// code fences), as (text as written, anchor), in order.
#[derive(Debug, Default)]
pub struct Toc {
    entries: Vec<(String, String)>,
}

impl Toc {
    /// The headings of `md`.
    pub fn of(md: &str) -> Self {
        let mut anchors = Anchors::default();
        let mut fenced = false;
        let mut entries = Vec::new();
        for line in md.lines() {
            if line.starts_with("```") {
                fenced = !fenced;
                continue;
            }
            let hashes = line.chars().take_while(|&c| c == '#').count();
            if fenced || !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
                continue;
            }
            let text = line[hashes..].trim().to_string();
            let anchor = anchors.next(&text);
            entries.push((text, anchor));
        }
        Self { entries }
    }

    /// The anchor of the first heading `text` after the first heading `after` (from the
    /// start when `after` is `None`).
    pub fn find(&self, after: Option<&str>, text: &str) -> Option<&str> {
        let start = match after {
            Some(a) => self.entries.iter().position(|(t, _)| t == a)? + 1,
            None => 0,
        };
        self.entries[start..]
            .iter()
            .find(|(t, _)| t == text)
            .map(|(_, a)| a.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_follow_github() {
        // Anchors GitHub shows for these headings.
        assert_eq!(slug("Claims (spec §6)"), "claims-spec-6");
        assert_eq!(slug("Preset paper-figures"), "preset-paper-figures");
        assert_eq!(slug("Cycle-time budget"), "cycle-time-budget");
        assert_eq!(
            slug("Firmware faults (PIL on QEMU, from cargo xtask pil)"),
            "firmware-faults-pil-on-qemu-from-cargo-xtask-pil"
        );
        let mut a = Anchors::default();
        assert_eq!(a.next("Metrics"), "metrics");
        assert_eq!(a.next("Metrics"), "metrics-1");
        assert_eq!(a.next("Metrics"), "metrics-2");
    }

    #[test]
    fn headings_are_found_in_order_and_numbered() {
        let md = "# T\n\n## A\n### Claims\n```\n# not a heading\n```\n## B\n### Claims\n#nope\n";
        let toc = Toc::of(md);
        assert_eq!(toc.find(None, "T"), Some("t"));
        assert_eq!(toc.find(Some("A"), "Claims"), Some("claims"));
        assert_eq!(toc.find(Some("B"), "Claims"), Some("claims-1"));
        assert_eq!(toc.find(None, "not a heading"), None);
        assert_eq!(toc.find(None, "nope"), None);
        assert_eq!(toc.find(Some("missing"), "Claims"), None);
    }
}
