//! Where an error is in a TOML source, and what to say about it: shared by every
//! config parser of the workspace (the plant's here, the SIL scenario's).
//!
//! Maps a field path back to its line, for errors found after parsing.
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
pub fn line_of(source: &str, offset: usize) -> usize {
    let end = offset.min(source.len());
    source.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line of the deepest item along `path` (`a.b[2].c`) in `source`, if any of it
/// is written: a field left at its default points at the table that would hold it.
pub fn line_of_path(source: &str, path: &str) -> Option<usize> {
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

/// The message of a `toml` parse or type error, never empty.
///
/// `toml` 0.8 gives no message for a character the grammar does not allow where it
/// stands (a control character in a comment, for one); then this names the
/// character at the error's span.
pub fn message_of(source: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim();
    if !message.is_empty() {
        return message.to_owned();
    }
    let found = error
        .span()
        .and_then(|span| source.get(span.start..)?.chars().next());
    match found {
        Some(c) => format!(
            "invalid TOML: character {c:?} (U+{:04X}) is not allowed here",
            u32::from(c)
        ),
        None => "invalid TOML".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "a = 1\n[t]\nx = 2\n[[list]]\nv = 3\n[[list]]\nv = [4, 5]\n";

    #[test]
    fn finds_keys_tables_and_list_items() {
        assert_eq!(line_of_path(SRC, "a"), Some(1));
        assert_eq!(line_of_path(SRC, "t.x"), Some(3));
        assert_eq!(line_of_path(SRC, "list[1].v"), Some(7));
        assert_eq!(line_of_path(SRC, "list[0].v"), Some(5));
    }

    #[test]
    fn a_default_field_points_at_its_table() {
        assert_eq!(line_of_path(SRC, "t.missing"), Some(2));
        assert_eq!(line_of_path(SRC, "nothing.here"), None);
    }

    #[test]
    fn a_message_toml_leaves_empty_names_the_character() {
        let source = "a = 1\n# com\u{b}ment\n";
        let error = toml::from_str::<toml::Value>(source).unwrap_err();
        assert!(
            error.message().trim().is_empty(),
            "toml now has a message: fine, drop the fallback"
        );
        let m = message_of(source, &error);
        assert!(m.contains("U+000B"), "{m}");
        assert_eq!(error.span().map(|s| line_of(source, s.start)), Some(2));
    }

    #[test]
    fn a_message_toml_gives_is_kept() {
        let source = "a = \n";
        let error = toml::from_str::<toml::Value>(source).unwrap_err();
        assert_eq!(message_of(source, &error), error.message().trim());
        assert!(!message_of(source, &error).is_empty());
    }
}
