//! Checks the raw tree against the language description in [`spec`](super::spec) and
//! turns it into a checked tree: quantities in SI, defaults filled in, spans kept.
//!
//! Every violation is reported, not just the first: a bad field is left out of the
//! checked tree, and reading goes on with its siblings.

use super::board::analog_pin;
use super::spec::{Field, Presence, Range, Ty, DESIGN};
use super::tree::{self, Node, Val};
use super::units::{self, Dim, QtyError};
use crate::diag::{Code, Diagnostic, Span};

/// A checked value.
#[derive(Clone, Debug, PartialEq)]
pub enum V {
    Int(i64),
    /// A plain number or a quantity in SI.
    Num(f64),
    Str(String),
    Bool(bool),
    List(Vec<C>),
    Table(CTable),
}

/// A checked value with its span. `given` is false for filled-in defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct C {
    pub v: V,
    pub span: Span,
    pub given: bool,
}

/// A checked table: its fields in the order of the language description, so that
/// everything derived from it is deterministic.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CTable {
    pub fields: Vec<(String, C)>,
}

impl CTable {
    pub fn get(&self, key: &str) -> Option<&C> {
        self.fields.iter().find(|(k, _)| k == key).map(|(_, c)| c)
    }
}

/// Reads a whole design tree. Returns the checked tree only if nothing was wrong.
pub fn read(doc: &Node, diags: &mut Vec<Diagnostic>) -> Option<C> {
    let before = diags.len();
    let c = check_table(DESIGN, doc, "", diags);
    if diags[before..].iter().any(Diagnostic::is_error) {
        None
    } else {
        Some(c)
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn check_table(fields: &'static [Field], node: &Node, path: &str, diags: &mut Vec<Diagnostic>) -> C {
    let Val::Table(t) = &node.val else {
        diags.push(wrong_type(node, path, "a table"));
        return C { v: V::Table(CTable::default()), span: node.span.clone(), given: true };
    };
    for e in &t.entries {
        if !fields.iter().any(|f| f.name == e.key) {
            diags.push(unknown_field(&e.key, &e.key_span, fields, path));
        }
    }
    let mut out = CTable::default();
    for fld in fields {
        let fpath = join(path, fld.name);
        match t.get(fld.name) {
            Some(n) => {
                if let Some(c) = check(&fld.ty, n, &fpath, diags) {
                    out.fields.push((fld.name.to_string(), c));
                }
            }
            None => match fld.presence {
                Presence::Required => diags.push(missing_field(fld, &fpath, node)),
                Presence::Optional => {}
                Presence::Default(lit) => {
                    if let Some(mut c) = default_value(fld, lit, &fpath, &node.span, diags) {
                        c.given = false;
                        out.fields.push((fld.name.to_string(), c));
                    }
                }
            },
        }
    }
    C { v: V::Table(out), span: node.span.clone(), given: true }
}

fn default_value(fld: &'static Field, lit: &str, path: &str, at: &Span, diags: &mut Vec<Diagnostic>) -> Option<C> {
    let node = match toml::de::DeValue::parse(lit) {
        Ok(_) => {
            // Parse again through our own converter, with every span set to the table.
            let wrapped = format!("v = {lit}");
            let doc = tree::parse(at.file, &wrapped).ok()?;
            let Val::Table(t) = doc.val else { return None };
            let mut n = t.entries.into_iter().next()?.node;
            respan(&mut n, at);
            n
        }
        Err(_) => {
            diags.push(Diagnostic::error(Code::Internal, format!("default of `{path}` is not TOML: {lit}")));
            return None;
        }
    };
    let mut inner = Vec::new();
    let c = check(&fld.ty, &node, path, &mut inner);
    if inner.iter().any(Diagnostic::is_error) {
        diags.push(Diagnostic::error(Code::Internal, format!("default of `{path}` does not check: {lit}")));
        return None;
    }
    c
}

fn respan(n: &mut Node, at: &Span) {
    n.span = at.clone();
    match &mut n.val {
        Val::Array(items) => items.iter_mut().for_each(|x| respan(x, at)),
        Val::Table(t) => t.entries.iter_mut().for_each(|e| {
            e.key_span = at.clone();
            respan(&mut e.node, at)
        }),
        _ => {}
    }
}

fn check(ty: &'static Ty, node: &Node, path: &str, diags: &mut Vec<Diagnostic>) -> Option<C> {
    let span = node.span.clone();
    let mk = |v| Some(C { v, span: node.span.clone(), given: true });
    match ty {
        Ty::Int { min, max } => {
            let n = match &node.val {
                Val::Int(n) => *n,
                Val::Float(x) if x.fract() == 0.0 && x.is_finite() && x.abs() < 9e15 => *x as i64,
                Val::Float(x) => {
                    diags.push(
                        wrong_type(node, path, "a whole number")
                            .hint(format!("write a whole number, for example `{}`", x.round().max(*min as f64))),
                    );
                    return None;
                }
                _ => {
                    diags.push(wrong_type(node, path, "a whole number"));
                    return None;
                }
            };
            if n < *min || n > *max {
                diags.push(
                    Diagnostic::error(Code::OutOfRange, format!("`{path}` must be between {min} and {max}, found {n}"))
                        .at(span, format!("{n} is out of range"))
                        .hint(if n < *min { format!("use at least {min}") } else { format!("use at most {max}") }),
                );
                return None;
            }
            mk(V::Int(n))
        }
        Ty::Num(range) => {
            let x = match &node.val {
                Val::Int(n) => *n as f64,
                Val::Float(x) => *x,
                Val::Str(s) if units::parse_quantity(s).is_ok() => {
                    diags.push(
                        Diagnostic::error(Code::WrongDimension, format!("`{path}` is a plain number, without a unit"))
                            .at(span, "has a unit")
                            .hint(format!("drop the unit and the quotes: `{} = {}`", last(path), leading_number(s))),
                    );
                    return None;
                }
                _ => {
                    diags.push(wrong_type(node, path, "a number"));
                    return None;
                }
            };
            if !range.contains(x) {
                diags.push(out_of_range(path, &span, x, range, Dim::NONE));
                return None;
            }
            mk(V::Num(x))
        }
        Ty::Qty(dim, range) => {
            let x = quantity(node, path, *dim, diags)?;
            if !range.contains(x) {
                diags.push(out_of_range(path, &span, x, range, *dim));
                return None;
            }
            mk(V::Num(x))
        }
        Ty::Str => match &node.val {
            Val::Str(s) => mk(V::Str(s.clone())),
            _ => {
                diags.push(wrong_type(node, path, "a string"));
                None
            }
        },
        Ty::Enum(words) => match &node.val {
            Val::Str(s) if words.contains(&s.as_str()) => mk(V::Str(s.clone())),
            Val::Str(s) => {
                let mut d = Diagnostic::error(
                    Code::OutOfRange,
                    format!("`{path}` must be one of {}, found \"{s}\"", list_words(words)),
                )
                .at(span, "not one of the allowed words");
                if let Some(best) = closest(s, words.iter().copied()) {
                    d = d.hint(format!("did you mean \"{best}\"?"));
                }
                diags.push(d);
                None
            }
            _ => {
                diags.push(wrong_type(node, path, &format!("one of {}", list_words(words))));
                None
            }
        },
        Ty::Bool => match &node.val {
            Val::Bool(b) => mk(V::Bool(*b)),
            _ => {
                diags.push(wrong_type(node, path, "true or false"));
                None
            }
        },
        Ty::List { item, min, max } => {
            let Val::Array(items) = &node.val else {
                diags.push(wrong_type(node, path, "a list"));
                return None;
            };
            if items.len() < *min || items.len() > *max {
                diags.push(
                    Diagnostic::error(
                        Code::LengthMismatch,
                        format!("`{path}` must have between {min} and {max} items, found {}", items.len()),
                    )
                    .at(span.clone(), format!("{} items", items.len())),
                );
            }
            let mut out = Vec::new();
            let mut ok = true;
            for (i, n) in items.iter().enumerate() {
                match check(item, n, &format!("{path}[{i}]"), diags) {
                    Some(c) => out.push(c),
                    None => ok = false,
                }
            }
            if ok {
                mk(V::List(out))
            } else {
                None
            }
        }
        Ty::Table(fields) => Some(check_table(fields, node, path, diags)),
        Ty::Tables(fields) => {
            let Val::Array(items) = &node.val else {
                diags.push(wrong_type(node, path, "a list of tables ([[...]])"));
                return None;
            };
            let out =
                items.iter().enumerate().map(|(i, n)| check_table(fields, n, &format!("{path}[{i}]"), diags)).collect();
            mk(V::List(out))
        }
        Ty::Map(value) => {
            let Val::Table(t) = &node.val else {
                diags.push(wrong_type(node, path, "a table"));
                return None;
            };
            let mut out = CTable::default();
            for e in &t.entries {
                if let Some(c) = check(value, &e.node, &join(path, &e.key), diags) {
                    out.fields.push((e.key.clone(), c));
                }
            }
            // Map keys keep source order; sort them for determinism.
            out.fields.sort_by(|a, b| a.0.cmp(&b.0));
            mk(V::Table(out))
        }
        Ty::Routing => match &node.val {
            Val::Str(s) if s == "auto" => mk(V::Str("auto".into())),
            Val::Array(_) => {
                const ROW: Ty = Ty::List { item: &PATH, min: 1, max: 16 };
                const PATH: Ty = Ty::Int { min: 1, max: 16 };
                const ROWS: Ty = Ty::List { item: &ROW, min: 1, max: 64 };
                check(&ROWS, node, path, diags)
            }
            _ => {
                diags.push(
                    wrong_type(node, path, "\"auto\" or a list of rows of path numbers")
                        .hint("Table 2.1 is `routing = [[3, 2, 1, 4], [2, 1, 4, 3], [1, 4, 3, 2], [4, 3, 2, 1]]`"),
                );
                None
            }
        },
        Ty::Pin => match &node.val {
            Val::Int(n) if (0..=69).contains(n) => mk(V::Int(*n)),
            Val::Str(s) if analog_pin(s).is_some() => mk(V::Int(analog_pin(s).map_or(0, i64::from))),
            Val::Int(n) => {
                diags.push(
                    Diagnostic::error(Code::OutOfRange, format!("`{path}`: pin {n} does not exist on the board"))
                        .at(span, "no such pin")
                        .hint("Mega 2560 digital pins are 0-53; analog inputs are \"A0\" to \"A15\""),
                );
                None
            }
            _ => {
                diags.push(wrong_type(node, path, "a pin number or an analog pin name such as \"A0\""));
                None
            }
        },
        Ty::Chamber => match &node.val {
            Val::Str(s) if chamber(s).is_some() => mk(V::Str(s.clone())),
            _ => {
                diags.push(wrong_type(node, path, "a chamber position").hint(
                    "write a side and a segment: \"left-proximal\", \"right-distal\", or \"left-1\" ... \"right-8\"",
                ));
                None
            }
        },
    }
}

/// Parses a chamber position into its side and segment index from the tail, 0-based.
pub fn chamber(s: &str) -> Option<(super::Side, usize)> {
    let (side, seg) = s.split_once('-')?;
    let side = super::Side::parse(side)?;
    let seg = match seg {
        "proximal" => 0,
        "distal" => 1,
        n => n.parse::<usize>().ok().filter(|k| (1..=8).contains(k))? - 1,
    };
    Some((side, seg))
}

fn quantity(node: &Node, path: &str, dim: Dim, diags: &mut Vec<Diagnostic>) -> Option<f64> {
    let span = node.span.clone();
    let unit = dim.example_unit();
    let s = match &node.val {
        Val::Str(s) => s,
        Val::Int(_) | Val::Float(_) => {
            let text = match &node.val {
                Val::Int(n) => n.to_string(),
                Val::Float(x) => x.to_string(),
                _ => unreachable!(),
            };
            diags.push(
                Diagnostic::error(Code::MissingUnit, format!("`{path}` needs a unit: it is {}", dim.describe()))
                    .at(span, "bare number")
                    .hint(format!("write `{} = \"{text} {unit}\"`", last(path))),
            );
            return None;
        }
        _ => {
            diags.push(
                wrong_type(node, path, &format!("{} written as a string with a unit", dim.describe()))
                    .hint(format!("for example `{} = \"1 {unit}\"`", last(path))),
            );
            return None;
        }
    };
    // Offsets in the string map to the source only when the node is a plain string
    // literal spanning the quotes; point at the whole value otherwise.
    let inner = |off: usize, len: usize| {
        let start = span.range.start + 1 + off;
        if start + len < span.range.end {
            Span::new(span.file, start..start + len)
        } else {
            span.clone()
        }
    };
    match units::parse_quantity(s) {
        Ok(q) if q.dim == dim => Some(q.si),
        Ok(q) => {
            diags.push(
                Diagnostic::error(
                    Code::WrongDimension,
                    format!("`{path}` takes {}, but \"{s}\" is {}", dim.describe(), q.dim.describe()),
                )
                .at(span, format!("expected {}", dim.describe()))
                .hint(format!("give it in {unit}, for example `{} = \"1 {unit}\"`", last(path))),
            );
            None
        }
        Err(QtyError::NoUnit) => {
            diags.push(
                Diagnostic::error(Code::MissingUnit, format!("`{path}` needs a unit: it is {}", dim.describe()))
                    .at(span, "no unit")
                    .hint(format!("write `{} = \"{} {unit}\"`", last(path), s.trim())),
            );
            None
        }
        Err(QtyError::NoNumber) => {
            diags.push(
                Diagnostic::error(Code::BadQuantity, format!("`{path}` must start with a number, found \"{s}\""))
                    .at(span, "no number")
                    .hint(format!("for example `{} = \"1 {unit}\"`", last(path))),
            );
            None
        }
        Err(QtyError::UnknownUnit { unit: u, offset }) => {
            let mut d = Diagnostic::error(Code::BadQuantity, format!("unknown unit `{u}` in `{path}`"))
                .at(inner(offset, u.len()), "unknown unit");
            if let Some(best) = closest(&u, units::unit_names()) {
                d = d.hint(format!("did you mean `{best}`?"));
            }
            diags.push(d.hint(format!("`{path}` takes {}, for example \"1 {unit}\"", dim.describe())));
            None
        }
        Err(QtyError::Malformed { offset, what }) => {
            diags.push(
                Diagnostic::error(Code::BadQuantity, format!("cannot read the quantity in `{path}`: {what}"))
                    .at(inner(offset, 1), what)
                    .hint(format!("write a number and a unit, for example \"1 {unit}\"")),
            );
            None
        }
    }
}

fn last(path: &str) -> &str {
    let tail = path.rsplit('.').next().unwrap_or(path);
    tail.split('[').next().unwrap_or(tail)
}

fn leading_number(s: &str) -> String {
    s.split_whitespace().next().unwrap_or("1").to_string()
}

fn list_words(words: &[&str]) -> String {
    words.iter().map(|w| format!("\"{w}\"")).collect::<Vec<_>>().join(", ")
}

/// The closest candidate by edit similarity, if any is close enough to be a typo.
pub fn closest<'a>(word: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .map(|c| (strsim::jaro_winkler(&word.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

fn wrong_type(node: &Node, path: &str, expected: &str) -> Diagnostic {
    let path = if path.is_empty() { "the design" } else { path };
    Diagnostic::error(Code::WrongType, format!("`{path}` must be {expected}, found {}", node.val.kind()))
        .at(node.span.clone(), format!("expected {expected}"))
        .hint(match spec_example(path) {
            Some(ex) => format!("for example `{ex}`"),
            None => format!("`{}` takes {expected}; `snakec schema --markdown` lists every field", last(path)),
        })
}

/// An example line for a field, from its default or its type.
fn spec_example(path: &str) -> Option<String> {
    let parts: Vec<&str> = path.split('.').map(|p| p.split('[').next().unwrap_or(p)).collect();
    let f = super::spec::lookup(&parts)?;
    match (&f.presence, &f.ty) {
        (Presence::Default(lit), Ty::Int { .. } | Ty::Num(_) | Ty::Qty(..) | Ty::Enum(_) | Ty::Bool) => {
            Some(format!("{} = {lit}", f.name))
        }
        (_, Ty::Int { min, .. }) => Some(format!("{} = {}", f.name, (*min).max(1))),
        (_, Ty::Qty(dim, _)) => Some(format!("{} = \"1 {}\"", f.name, dim.example_unit())),
        (_, Ty::Enum(words)) => Some(format!("{} = \"{}\"", f.name, words[0])),
        _ => None,
    }
}

fn unknown_field(key: &str, span: &Span, fields: &'static [Field], path: &str) -> Diagnostic {
    let place = if path.is_empty() { "at the top level".to_string() } else { format!("in [{path}]") };
    let mut d = Diagnostic::error(Code::UnknownField, format!("unknown field `{key}` {place}"))
        .at(span.clone(), "unknown field");
    if let Some(best) = closest(key, fields.iter().map(|f| f.name)) {
        d = d.hint(format!("did you mean `{best}`?"));
    } else if let Some(home) = home_of(key, DESIGN, "") {
        d = d.hint(format!("`{key}` is a field of [{home}]"));
    } else {
        let names: Vec<_> = fields.iter().map(|f| f.name).collect();
        d = d.hint(format!("known fields here: {}", names.join(", ")));
    }
    d
}

/// The table that defines a field of this name, for "it belongs elsewhere" hints.
fn home_of(key: &str, fields: &'static [Field], path: &str) -> Option<String> {
    for f in fields {
        if let Ty::Table(sub) | Ty::Tables(sub) = &f.ty {
            let p = join(path, f.name);
            if sub.iter().any(|s| s.name == key) {
                return Some(p);
            }
            if let Some(h) = home_of(key, sub, &p) {
                return Some(h);
            }
        }
    }
    None
}

fn missing_field(fld: &Field, path: &str, table: &Node) -> Diagnostic {
    let example = match &fld.ty {
        Ty::Qty(dim, _) => format!("{} = \"... {}\"", fld.name, dim.example_unit()),
        Ty::Enum(words) => format!("{} = \"{}\"", fld.name, words[0]),
        Ty::Table(_) => format!("[{path}]"),
        _ => format!("{} = ...", fld.name),
    };
    let at = match &table.val {
        // Point at the table header when there is one, else at the start of the file.
        Val::Table(t) if !t.entries.is_empty() && table.span.range.start > 0 => table.span.clone(),
        _ => Span::new(table.span.file, table.span.range.start..table.span.range.start),
    };
    Diagnostic::error(Code::MissingField, format!("missing field `{path}`"))
        .at(at, format!("`{}` is required here", fld.name))
        .hint(format!("add `{example}`: {}", fld.doc))
}

/// The range error of the reader; sweeps use it for values they set directly.
pub fn out_of_range(path: &str, span: &Span, x: f64, r: &Range, dim: Dim) -> Diagnostic {
    let unit = dim.example_unit();
    let scale =
        if unit.is_empty() { 1.0 } else { units::parse_quantity(&format!("1 {unit}")).map(|q| q.si).unwrap_or(1.0) };
    let show = |v: f64| {
        if v.is_infinite() {
            if v > 0.0 {
                "∞".to_string()
            } else {
                "-∞".to_string()
            }
        } else {
            let s = format!("{:.6}", v / scale);
            let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
            if unit.is_empty() {
                s
            } else {
                format!("{s} {unit}")
            }
        }
    };
    let lo = if r.lo_open { "(" } else { "[" };
    let hi = if r.hi_open { ")" } else { "]" };
    let what = if x.is_nan() { "not a number".to_string() } else { show(x) };
    let hint = if !x.is_nan() && (x < r.lo || (r.lo_open && x == r.lo)) {
        if r.lo == 0.0 && r.lo_open {
            "it must be positive".to_string()
        } else {
            format!("use at least {}", show(r.lo))
        }
    } else {
        format!("use a value in {lo}{}, {}{hi}", show(r.lo), show(r.hi))
    };
    Diagnostic::error(
        Code::OutOfRange,
        format!("`{path}` must be in {lo}{}, {}{hi}, found {what}", show(r.lo), show(r.hi)),
    )
    .at(span.clone(), "out of range")
    .hint(hint)
}
