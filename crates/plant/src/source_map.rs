//! Maps a field path back to its line in a TOML source, for errors found after parsing.
//!
//! Parsing errors carry a byte span from `toml`; errors found by `validate()` only know
//! the field path. This re-parses the source with `toml_edit` (which keeps spans) and
//! walks the path to the deepest item that exists: a field left at its default points
//! at the table that would hold it.

use toml_edit::{ImDocument, Item, Table, Value};

/// One step of a field path: a table key or a list index.
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// Splits `a.b[2].c` into `a`, `b`, `[2]`, `c`.
fn segments(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Segment::Key(key));
        }
        while let Some((index, tail)) = rest.split_once(']') {
            if let Ok(i) = index.parse() {
                out.push(Segment::Index(i));
            }
            rest = tail.strip_prefix('[').unwrap_or(tail);
        }
    }
    out
}

/// A position in the parsed document.
#[derive(Clone, Copy)]
enum Node<'a> {
    Table(&'a Table),
    Item(&'a Item),
    Value(&'a Value),
}

impl<'a> Node<'a> {
    /// The child at `segment` and the byte offset where it is written.
    fn child(self, segment: &Segment<'_>) -> Option<(Node<'a>, Option<usize>)> {
        let keyed = |found: Option<(&'a toml_edit::Key, &'a Item)>| {
            found.map(|(key, item)| {
                let at = key.span().or_else(|| item.span()).map(|s| s.start);
                (Node::Item(item), at)
            })
        };
        match (self, segment) {
            (Node::Table(t), Segment::Key(k)) => keyed(t.get_key_value(k)),
            (Node::Item(Item::Table(t)), Segment::Key(k)) => keyed(t.get_key_value(k)),
            (Node::Item(Item::Value(Value::InlineTable(t))), Segment::Key(k))
            | (Node::Value(Value::InlineTable(t)), Segment::Key(k)) => keyed(t.get_key_value(k)),
            (Node::Item(Item::ArrayOfTables(a)), Segment::Index(i)) => a
                .get(*i)
                .map(|t| (Node::Table(t), t.span().map(|s| s.start))),
            (Node::Item(Item::Value(Value::Array(a))), Segment::Index(i))
            | (Node::Value(Value::Array(a)), Segment::Index(i)) => a
                .get(*i)
                .map(|v| (Node::Value(v), v.span().map(|s| s.start))),
            _ => None,
        }
    }
}

/// 1-based line of byte offset `offset` in `source`.
pub(crate) fn line_of(source: &str, offset: usize) -> usize {
    let end = offset.min(source.len());
    source.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line of the deepest item along `path` in `source`, if any of it exists.
pub(crate) fn line_of_path(source: &str, path: &str) -> Option<usize> {
    let document = ImDocument::parse(source).ok()?;
    let mut node = Node::Table(document.as_table());
    let mut offset = None;
    for segment in segments(path) {
        let Some((child, at)) = node.child(&segment) else {
            break;
        };
        offset = at.or(offset);
        node = child;
    }
    offset.map(|o| line_of(source, o))
}
