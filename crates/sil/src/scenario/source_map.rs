//! Field path → line in a TOML source, for errors found after parsing.
//!
//! `validate()` knows the dotted path of a bad value (`plant.terrain.regions[1].mu_rr`)
//! but not where it is written. This walks the path through a span-keeping parse
//! (`toml_edit`) to the deepest part that is written in the file: a value left at its
//! default points at the table that would hold it.

use toml_edit::{ImDocument, Item, Table, Value};

/// A position in the parsed document.
#[derive(Clone, Copy)]
enum Node<'a> {
    Table(&'a Table),
    Item(&'a Item),
    Value(&'a Value),
}

impl<'a> Node<'a> {
    /// The child named `key` and the byte offset of its key.
    fn key(self, key: &str) -> Option<(Node<'a>, Option<usize>)> {
        let table = match self {
            Node::Table(t) => Some(t as &dyn toml_edit::TableLike),
            Node::Item(i) => i.as_table_like(),
            Node::Value(v) => v.as_inline_table().map(|t| t as &dyn toml_edit::TableLike),
        }?;
        let (k, item) = table.get_key_value(key)?;
        let at = k.span().or_else(|| item.span()).map(|s| s.start);
        Some((Node::Item(item), at))
    }

    /// The list element `index` and its byte offset.
    fn index(self, index: usize) -> Option<(Node<'a>, Option<usize>)> {
        match self {
            Node::Item(Item::ArrayOfTables(a)) => {
                let t = a.get(index)?;
                Some((Node::Table(t), t.span().map(|s| s.start)))
            }
            Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)) => {
                let v = a.get(index)?;
                Some((Node::Value(v), v.span().map(|s| s.start)))
            }
            _ => None,
        }
    }
}

/// One step along a field path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// 1-based line of byte `offset` in `source`.
pub(crate) fn line_of(source: &str, offset: usize) -> usize {
    let end = offset.min(source.len());
    1 + source.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// The line of the deepest written part of `path` (`a.b[2].c`), if any part is written.
pub(crate) fn line_of_path(source: &str, path: &str) -> Option<usize> {
    let document = ImDocument::parse(source).ok()?;
    let mut node = Node::Table(document.as_table());
    let mut offset = None;
    'walk: for part in path.split('.') {
        let (key, indices) = part.split_once('[').unwrap_or((part, ""));
        let mut steps: Vec<Step<'_>> = Vec::new();
        if !key.is_empty() {
            steps.push(Step::Key(key));
        }
        steps.extend(
            indices
                .split('[')
                .filter_map(|i| i.strip_suffix(']')?.parse().ok())
                .map(Step::Index),
        );
        for step in steps {
            let found = match step {
                Step::Key(k) => node.key(k),
                Step::Index(i) => node.index(i),
            };
            let Some((child, at)) = found else {
                break 'walk;
            };
            offset = at.or(offset);
            node = child;
        }
    }
    offset.map(|o| line_of(source, o))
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
}
