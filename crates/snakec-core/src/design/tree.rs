//! The raw design: an owned TOML tree in which every key and value keeps its span.
//!
//! Parsing never stops at the first problem: all TOML syntax errors are collected.
//! `--set` overrides are parsed into the same tree, with spans into a pseudo-file that
//! holds the override text, so that they are checked exactly like the file.

use crate::diag::{Code, Diagnostic, FileId, Span};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

#[derive(Clone, Debug, PartialEq)]
pub enum Val {
    Str(String),
    Int(i64),
    Float(f64),
    Bool(bool),
    Datetime,
    Array(Vec<Node>),
    Table(Table),
}

impl Val {
    /// The TOML type name, for "expected X, found Y" messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Val::Str(_) => "a string",
            Val::Int(_) => "an integer",
            Val::Float(_) => "a float",
            Val::Bool(_) => "a boolean",
            Val::Datetime => "a date-time",
            Val::Array(_) => "a list",
            Val::Table(_) => "a table",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub val: Val,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub key: String,
    pub key_span: Span,
    pub node: Node,
}

/// A table, in source order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub entries: Vec<Entry>,
}

impl Table {
    pub fn get(&self, key: &str) -> Option<&Node> {
        self.entries.iter().find(|e| e.key == key).map(|e| &e.node)
    }

    pub fn entry(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.key == key)
    }

    fn get_mut(&mut self, key: &str) -> Option<&mut Node> {
        self.entries.iter_mut().find(|e| e.key == key).map(|e| &mut e.node)
    }
}

/// Parses a TOML document. On syntax errors returns every one of them.
pub fn parse(file: FileId, text: &str) -> Result<Node, Vec<Diagnostic>> {
    let (doc, errors) = DeTable::parse_recoverable(text);
    if !errors.is_empty() {
        return Err(errors.iter().map(|e| syntax_error(file, text, e.message(), e.span())).collect());
    }
    let span = Span::new(file, 0..text.len());
    Ok(Node { val: Val::Table(convert_table(file, doc.into_inner())), span })
}

fn syntax_error(file: FileId, text: &str, message: &str, span: Option<std::ops::Range<usize>>) -> Diagnostic {
    let range = span.unwrap_or(text.len()..text.len());
    let first = message.lines().next().unwrap_or("invalid TOML").trim().to_string();
    let mut d = Diagnostic::error(Code::Syntax, format!("invalid TOML: {first}")).at(Span::new(file, range), "here");
    d = d.hint("quantities are strings: write `amplitude = \"25 psi\"`; see `snakec explain E0001`");
    d
}

fn convert_table(file: FileId, t: DeTable<'_>) -> Table {
    let entries = t
        .into_iter()
        .map(|(k, v)| {
            let key_span = Span::new(file, k.span());
            Entry { key: k.into_inner().into_owned(), key_span, node: convert(file, v) }
        })
        .collect();
    Table { entries }
}

fn convert(file: FileId, v: Spanned<DeValue<'_>>) -> Node {
    let span = Span::new(file, v.span());
    let val = match v.into_inner() {
        DeValue::String(s) => Val::Str(s.into_owned()),
        DeValue::Integer(i) => {
            let digits = i.as_str().replace('_', "");
            let digits = digits.trim_start_matches("0x").trim_start_matches("0o").trim_start_matches("0b");
            match i64::from_str_radix(digits, i.radix()) {
                Ok(n) => Val::Int(n),
                // Beyond i64: keep it as a float so that the range check reports it.
                Err(_) => Val::Float(digits.parse().unwrap_or(f64::INFINITY)),
            }
        }
        DeValue::Float(f) => Val::Float(f.as_str().replace('_', "").parse().unwrap_or(f64::NAN)),
        DeValue::Boolean(b) => Val::Bool(b),
        DeValue::Datetime(_) => Val::Datetime,
        DeValue::Array(a) => Val::Array(a.into_iter().map(|x| convert(file, x)).collect()),
        DeValue::Table(t) => Val::Table(convert_table(file, t)),
    };
    Node { val, span }
}

/// One `--set path=value` override, already split.
pub struct Override {
    pub path: Vec<(String, Span)>,
    pub value: Node,
}

/// Parses `dotted.path=value`. The text is the whole pseudo-file `file`.
#[allow(clippy::result_large_err)] // one per --set argument, never in a loop
pub fn parse_override(file: FileId, text: &str) -> Result<Override, Diagnostic> {
    let whole = Span::new(file, 0..text.len());
    let Some(eq) = text.find('=') else {
        return Err(Diagnostic::error(Code::BadOverride, "override has no `=`")
            .at(whole, "expected `dotted.path=value`")
            .hint("for example `--set waveform.period=\"2 s\"`"));
    };
    let mut path = Vec::new();
    let mut offset = 0;
    for part in text[..eq].split('.') {
        let trimmed = part.trim();
        let start = offset + (part.len() - part.trim_start().len());
        if trimmed.is_empty() {
            return Err(Diagnostic::error(Code::BadOverride, "override path has an empty part")
                .at(Span::new(file, offset..offset + part.len().max(1)), "empty")
                .hint("write the path as table.field, for example `planar.modules`"));
        }
        path.push((trimmed.to_string(), Span::new(file, start..start + trimmed.len())));
        offset += part.len() + 1;
    }
    let raw = &text[eq + 1..];
    let vstart = eq + 1;
    let value = match DeValue::parse(raw) {
        Ok(v) => {
            let mut node = convert(file, v);
            shift(&mut node, vstart);
            node
        }
        // Not TOML: take the text as a string, so `--set waveform.amplitude=20psi` works.
        Err(_) => Node { val: Val::Str(raw.trim().to_string()), span: Span::new(file, vstart..text.len()) },
    };
    Ok(Override { path, value })
}

fn shift(node: &mut Node, by: usize) {
    node.span.range = node.span.range.start + by..node.span.range.end + by;
    match &mut node.val {
        Val::Array(items) => items.iter_mut().for_each(|n| shift(n, by)),
        Val::Table(t) => t.entries.iter_mut().for_each(|e| {
            e.key_span.range = e.key_span.range.start + by..e.key_span.range.end + by;
            shift(&mut e.node, by)
        }),
        _ => {}
    }
}

/// Applies an override to the document, creating tables on the way as needed.
/// A numeric path part indexes a list (`poses.0.name`).
#[allow(clippy::result_large_err)]
pub fn apply_override(doc: &mut Node, o: Override) -> Result<(), Diagnostic> {
    let mut cur = doc;
    let last = o.path.len() - 1;
    for (i, (part, span)) in o.path.iter().enumerate() {
        let is_last = i == last;
        match &mut cur.val {
            Val::Table(t) => {
                if t.get(part).is_none() {
                    let node = if is_last {
                        o.value.clone()
                    } else {
                        Node { val: Val::Table(Table::default()), span: span.clone() }
                    };
                    t.entries.push(Entry { key: part.clone(), key_span: span.clone(), node });
                    if is_last {
                        return Ok(());
                    }
                } else if is_last {
                    *t.get_mut(part).expect("checked above") = o.value.clone();
                    return Ok(());
                }
                cur = t.get_mut(part).expect("present or just inserted");
            }
            Val::Array(items) => {
                let Some(idx) = part.parse::<usize>().ok().filter(|&k| k < items.len()) else {
                    return Err(Diagnostic::error(
                        Code::BadOverride,
                        format!("`{part}` is not an index of this list of {} items", items.len()),
                    )
                    .at(span.clone(), "not a valid index")
                    .hint("list items are numbered from 0"));
                };
                if is_last {
                    items[idx] = o.value.clone();
                    return Ok(());
                }
                cur = &mut items[idx];
            }
            other => {
                return Err(Diagnostic::error(
                    Code::BadOverride,
                    format!("cannot set `{part}` inside {}", other.kind()),
                )
                .at(span.clone(), "the part before this is not a table"));
            }
        }
    }
    Ok(())
}
