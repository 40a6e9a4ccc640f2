//! Where each key of a scenario file was written. Parsing keeps the byte span of every key
//! and value by its path (`body`, `solver.tolerance_km`, `moons[0].radius_km`,
//! `legs[2].departure.moon`), so that a problem found after parsing (a moon the body lacks, a
//! negative tof) points at the file, line and column of the value at fault, and a problem the
//! TOML parser reports (an unknown or duplicate key) is named by its path.

use std::fmt;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A place in a scenario file (1-based line and column).
#[derive(Clone, Debug, PartialEq)]
pub struct Location {
    /// The file path (or another name for the text, such as "<built-in jovian-tour>").
    pub origin: String,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.origin, self.line, self.column)
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    // A span from the parser always starts on a character boundary; step back if not, so that
    // slicing cannot panic.
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// One key of the file and its value.
#[derive(Clone, Debug, PartialEq)]
struct Entry {
    path: String,
    /// The key as written (empty for an array element).
    key: Range<usize>,
    /// The value; a `[table]` or `[[array]]` item runs from its header to the next header.
    value: Range<usize>,
}

impl Entry {
    /// The length of the key or value that holds `span` (the key when both do), if one does.
    fn holding(&self, span: &Range<usize>) -> Option<usize> {
        let inside = |r: &Range<usize>| {
            r.start <= span.start
                && span.end <= r.end
                // An empty span at the very end of a range is just after it.
                && (span.start < r.end || r.start == r.end)
        };
        [&self.key, &self.value]
            .into_iter()
            .find(|r| inside(r))
            .map(|r| r.len())
    }
}

/// The spans of a parsed scenario text, by path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SourceMap {
    origin: String,
    text: String,
    entries: Vec<Entry>,
}

impl SourceMap {
    /// The spans of `doc`, the recoverable parse of `text`; `origin` names the text.
    pub fn new(text: &str, origin: &str, doc: &DeTable) -> SourceMap {
        let mut headers = Vec::new();
        collect_headers(text, doc, &mut headers);
        headers.sort_unstable();
        let mut map = SourceMap {
            origin: origin.to_string(),
            text: text.to_string(),
            entries: Vec::new(),
        };
        map.walk("", doc, &headers);
        map
    }

    /// The name of the text in locations.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    fn walk(&mut self, prefix: &str, table: &DeTable, headers: &[usize]) {
        for (k, v) in table.iter() {
            let path = join(prefix, k.get_ref());
            self.add(path, k.span(), v, headers);
        }
    }

    fn add(&mut self, path: String, key: Range<usize>, v: &Spanned<DeValue>, headers: &[usize]) {
        let span = v.span();
        let value = if is_header(&self.text, v) {
            let end = headers
                .iter()
                .copied()
                .find(|&h| h > span.start)
                .unwrap_or(self.text.len());
            span.start..end.max(span.end)
        } else {
            span
        };
        let me = self.entries.len();
        self.entries.push(Entry {
            path: path.clone(),
            key,
            value,
        });
        match v.get_ref() {
            DeValue::Table(t) => self.walk(&path, t, headers),
            DeValue::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    let at = x.span().start;
                    self.add(format!("{path}[{i}]"), at..at, x, headers);
                }
                // An array of tables' span is its first header: make it hold all its items,
                // so that an item, not the array, is the innermost path in each.
                let end = self.entries[me..].iter().map(|e| e.value.end).max();
                let entry = &mut self.entries[me];
                entry.value.end = entry.value.end.max(end.unwrap_or(0));
            }
            _ => {}
        }
    }

    /// The location of byte `offset`.
    pub fn location(&self, offset: usize) -> Location {
        let (line, column) = line_column(&self.text, offset);
        Location {
            origin: self.origin.clone(),
            line,
            column,
        }
    }

    /// The path of the innermost key or value that holds `span` ("" when none does: the top
    /// level).
    pub fn path_at(&self, span: &Range<usize>) -> &str {
        // Innermost: the smallest range that holds it; of equal ones, the deeper path.
        self.entries
            .iter()
            .filter_map(|e| {
                e.holding(span)
                    .map(|len| (len, usize::MAX - e.path.len(), e))
            })
            .min_by_key(|&(len, depth, _)| (len, depth))
            .map_or("", |(_, _, e)| e.path.as_str())
    }

    fn entry(&self, path: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.path == path)
    }

    /// Whether the file gives `path`.
    pub fn has(&self, path: &str) -> bool {
        self.entry(path).is_some()
    }

    /// Where the key `path` was written, if it was: the key, or the header of a `[table]`
    /// (the parser moves a table's key span to a repeated header).
    pub fn key_location(&self, path: &str) -> Option<Location> {
        self.entry(path)
            .map(|e| self.location(e.key.start.min(e.value.start)))
    }

    /// Where `path`'s value was written; for a path the file does not give (a default, a
    /// value derived from others), the nearest enclosing one that it does, else the start of
    /// the file.
    pub fn locate(&self, path: &str) -> Location {
        let mut p = path;
        loop {
            if let Some(e) = self.entry(p) {
                return self.location(e.value.start);
            }
            match parent(p) {
                Some(up) => p = up,
                None => return self.location(0),
            }
        }
    }

    /// The first line before the one at `offset` that reads the same (blanks and comments
    /// aside), e.g. the first of two `[solver]` headers, whose span the parser does not keep.
    pub fn same_line_before(&self, offset: usize) -> Option<Location> {
        let norm = |l: &str| -> String {
            let code = l.split('#').next().unwrap_or("");
            code.chars().filter(|c| !c.is_whitespace()).collect()
        };
        let (line, _) = line_column(&self.text, offset);
        let lines: Vec<&str> = self.text.split('\n').collect();
        let this = norm(lines.get(line - 1)?);
        let first = lines[..line - 1].iter().position(|l| norm(l) == this)?;
        Some(Location {
            origin: self.origin.clone(),
            line: first + 1,
            column: 1,
        })
    }

    /// The line that holds byte `offset`.
    pub fn line_at(&self, offset: usize) -> &str {
        let (line, _) = line_column(&self.text, offset);
        self.text.split('\n').nth(line - 1).unwrap_or("")
    }

    /// The text of `span` (empty when it is not in the text).
    pub fn text_of(&self, span: &Range<usize>) -> &str {
        self.text.get(span.clone()).unwrap_or("")
    }
}

/// Whether `v` is a `[table]` or an `[[array]]` item (written under a header line, so that its
/// span is the header alone).
fn is_header(text: &str, v: &Spanned<DeValue>) -> bool {
    matches!(v.get_ref(), DeValue::Table(_))
        && text
            .get(v.span().start..)
            .is_some_and(|t| t.starts_with('['))
}

fn collect_headers(text: &str, table: &DeTable, out: &mut Vec<usize>) {
    for (_, v) in table.iter() {
        collect_value_headers(text, v, out);
    }
}

fn collect_value_headers(text: &str, v: &Spanned<DeValue>, out: &mut Vec<usize>) {
    if is_header(text, v) {
        out.push(v.span().start);
    }
    match v.get_ref() {
        DeValue::Table(t) => collect_headers(text, t, out),
        DeValue::Array(a) => a.iter().for_each(|x| collect_value_headers(text, x, out)),
        _ => {}
    }
}

/// `prefix.key` (`key` at the top level).
pub fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The path one level up: `departure` for `departure.moon`, `legs` for `legs[2]`, None for a
/// top-level key.
pub fn parent(path: &str) -> Option<&str> {
    if path.is_empty() {
        return None;
    }
    let cut = if path.ends_with(']') {
        path.rfind('[')
    } else {
        path.rfind('.')
    };
    Some(cut.map_or("", |k| &path[..k]))
}

/// The path of field `field` of leg `index` (`-`: the leg's table).
pub fn leg_path(index: usize, field: &str) -> String {
    if field == "-" || field.is_empty() {
        format!("legs[{index}]")
    } else {
        format!("legs[{index}].{field}")
    }
}

/// A leg's index and field from a path: `legs[2].departure.moon` gives (2, `departure.moon`),
/// `legs[2]` gives (2, ``).
pub fn split_leg(path: &str) -> Option<(usize, &str)> {
    let rest = path.strip_prefix("legs[")?;
    let (index, rest) = rest.split_once(']')?;
    let index = index.parse().ok()?;
    match rest {
        "" => Some((index, "")),
        r => r.strip_prefix('.').map(|f| (index, f)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(text: &str) -> SourceMap {
        let (doc, errors) = DeTable::parse_recoverable(text);
        assert!(errors.is_empty(), "{errors:?}");
        SourceMap::new(text, "t.toml", doc.get_ref())
    }

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        let t = "a = 1\nbb = 2\né = 3\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 9), (2, 4));
        // 'é' is two bytes: the '=' after it is the third character.
        assert_eq!(line_column(t, 16), (3, 3));
        // Inside 'é' and past the end: no panic.
        assert_eq!(line_column(t, 14), (3, 1));
        assert_eq!(line_column(t, 1000).0, 4);
    }

    #[test]
    fn paths_point_at_their_values_and_missing_ones_at_the_nearest_given() {
        let text = "name = \"t\"\n[solver]\ntolerance_km = 1\n\n[[legs]]\nname = \"a\"\n\
                    departure = { moon = \"Io\" }\n[[legs]]\nnormal = [1, 2, 3]\n";
        let m = map(text);
        assert_eq!(m.locate("solver.tolerance_km").line, 3);
        assert_eq!(m.locate("solver.tolerance_km").column, 16);
        let moon = m.locate("legs[0].departure.moon");
        assert_eq!((moon.line, moon.column), (7, 22));
        // Not given: the leg's header.
        assert_eq!(m.locate("legs[1].tof").line, 8);
        assert_eq!(m.locate("legs[1].normal[2]").column, 17);
        assert_eq!(m.locate("moons[0].name").to_string(), "t.toml:1:1");
        // Inside the second leg's table, whose span is its header alone.
        let offset = text.find("normal").unwrap();
        assert_eq!(m.path_at(&(offset..offset + 6)), "legs[1].normal");
        let three = text.rfind('3').unwrap();
        assert_eq!(m.path_at(&(three..three + 1)), "legs[1].normal[2]");
        assert_eq!(m.path_at(&(0..4)), "name");
    }

    #[test]
    fn paths_split_into_leg_and_field() {
        assert_eq!(
            split_leg("legs[12].departure.moon"),
            Some((12, "departure.moon"))
        );
        assert_eq!(split_leg("legs[0]"), Some((0, "")));
        assert_eq!(split_leg("legsx[0]"), None);
        assert_eq!(split_leg("legs[a].tof"), None);
        assert_eq!(parent("legs[2].departure"), Some("legs[2]"));
        assert_eq!(parent("legs[2]"), Some("legs"));
        assert_eq!(parent("legs"), Some(""));
        assert_eq!(parent(""), None);
        assert_eq!(leg_path(3, "-"), "legs[3]");
        assert_eq!(leg_path(3, "tof"), "legs[3].tof");
    }
}
