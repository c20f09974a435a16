//! The shell blocks of a Markdown file and what each says about itself.
//!
//! A block is a fenced code block whose info string is `sh`. The HTML comments right
//! above it (invisible where the Markdown is rendered) say what to do with it:
//!
//! ```markdown
//! <!-- doc-test: run -->
//! <!-- doc-test: expect saved (generation 1) -->
//! ```sh
//! ndo-smc-ctl save
//! ```
//! ```
//!
//! `run`: run it, it must exit 0 and print every `expect` text; `skip REASON`: not run,
//! and the reason is shown. A block with neither is an error, so that no command is
//! added to the docs without a decision about its test.

use pulldown_cmark::{CodeBlockKind, Event, Parser, Tag, TagEnd};

/// The marker's prefix inside an HTML comment.
const MARKER: &str = "doc-test:";

/// What to do with a block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Action {
    /// Run it; its output must contain every text.
    Run {
        /// Texts the output must contain.
        expect: Vec<String>,
    },
    /// Not run, for this reason.
    Skip(String),
    /// No marker: an error.
    Unmarked,
    /// A marker that is neither `run`, `skip REASON` nor `expect TEXT` after `run`.
    Malformed(String),
}

/// One shell block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// 1-based line of its opening fence.
    pub line: usize,
    /// Its text, the commands.
    pub text: String,
    /// What its markers say.
    pub action: Action,
}

/// The marker texts (after `doc-test:`) of the HTML comments in `html`.
fn markers(html: &str) -> Vec<String> {
    html.split("<!--")
        .skip(1)
        .filter_map(|c| c.split("-->").next())
        .filter_map(|c| c.trim().strip_prefix(MARKER))
        .map(|m| m.trim().to_owned())
        .collect()
}

/// The action of a block whose preceding comments carry `markers`.
fn action(markers: &[String]) -> Action {
    let Some((first, rest)) = markers.split_first() else {
        return Action::Unmarked;
    };
    if let Some(reason) = first.strip_prefix("skip") {
        let reason = reason.trim();
        return if reason.is_empty() || !rest.is_empty() {
            Action::Malformed(format!("`skip` needs a reason and stands alone: {first:?}"))
        } else {
            Action::Skip(reason.to_owned())
        };
    }
    if first != "run" {
        return Action::Malformed(format!("expected `run` or `skip REASON`, got {first:?}"));
    }
    let mut expect = Vec::new();
    for m in rest {
        match m.strip_prefix("expect ") {
            Some(text) if !text.trim().is_empty() => expect.push(text.trim().to_owned()),
            _ => return Action::Malformed(format!("expected `expect TEXT`, got {m:?}")),
        }
    }
    Action::Run { expect }
}

/// The shell blocks of `markdown`, in order.
pub fn blocks(markdown: &str) -> Vec<Block> {
    let line_of = |offset: usize| markdown[..offset].matches('\n').count() + 1;
    let mut out = Vec::new();
    // The HTML blocks since the last other block: the comments right above a fence.
    let mut html = String::new();
    let mut in_html = false;
    let mut current: Option<Block> = None;
    for (event, range) in Parser::new(markdown).into_offset_iter() {
        match event {
            Event::Start(Tag::HtmlBlock) => in_html = true,
            Event::End(TagEnd::HtmlBlock) => in_html = false,
            Event::Html(text) if in_html => html.push_str(&text),
            Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) => {
                let is_shell = info.split_whitespace().next() == Some("sh");
                current = is_shell.then(|| Block {
                    line: line_of(range.start),
                    text: String::new(),
                    action: action(&markers(&html)),
                });
                html.clear();
            }
            Event::Text(text) => {
                if let Some(b) = current.as_mut() {
                    b.text.push_str(&text);
                }
            }
            Event::End(TagEnd::CodeBlock) => out.extend(current.take()),
            Event::Start(_) if !in_html => html.clear(),
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "# Title\n\n\
        <!-- doc-test: run -->\n<!-- doc-test: expect wrote my.toml -->\n\
        ```sh\nndo-smc-sil new --out my.toml\n```\n\n\
        Some text.\n\n\
        <!-- doc-test: skip needs a board on a serial port -->\n\
        ```sh\nndo-smc-ctl --port /dev/ttyUSB0 info\n```\n\n\
        <!-- doc-test: run -->\n\nA paragraph between the marker and the block.\n\n\
        ```sh\nls\n```\n\n\
        ```text\nnot a shell block\n```\n\n\
        <!-- doc-test: runn -->\n```sh\nls\n```\n";

    #[test]
    fn markers_give_each_shell_block_its_action_and_line() {
        let b = blocks(DOC);
        assert_eq!(b.len(), 4, "{b:#?}");
        assert_eq!(b[0].line, 5);
        assert_eq!(b[0].text, "ndo-smc-sil new --out my.toml\n");
        assert_eq!(
            b[0].action,
            Action::Run {
                expect: vec!["wrote my.toml".into()]
            }
        );
        assert_eq!(
            b[1].action,
            Action::Skip("needs a board on a serial port".into())
        );
        // A marker separated from the block by a paragraph does not count.
        assert_eq!(b[2].action, Action::Unmarked);
        assert!(matches!(b[3].action, Action::Malformed(_)), "{:?}", b[3]);
    }

    #[test]
    fn a_skip_without_a_reason_and_a_stray_expect_are_malformed() {
        for bad in [
            "<!-- doc-test: skip -->\n```sh\nls\n```\n",
            "<!-- doc-test: run -->\n<!-- doc-test: expected x -->\n```sh\nls\n```\n",
            "<!-- doc-test: skip why -->\n<!-- doc-test: expect x -->\n```sh\nls\n```\n",
        ] {
            let b = blocks(bad);
            assert!(matches!(b[0].action, Action::Malformed(_)), "{bad}: {b:?}");
        }
    }
}
