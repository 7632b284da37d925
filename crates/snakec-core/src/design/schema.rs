//! The design language rendered for other tools and for people: a JSON Schema for TOML
//! editors (taplo, Even Better TOML) and the Markdown field reference.
//!
//! Both are generated from [`spec`](super::spec), so they always match the reader.

use super::spec::{Field, Presence, Range, Ty, DESIGN};
use super::units::Dim;
use serde_json::{json, Map, Value};

/// The JSON Schema (draft 2020-12) of a design file.
pub fn json_schema() -> Value {
    let mut root = table_schema(DESIGN);
    if let Value::Object(m) = &mut root {
        m.insert("$schema".into(), json!("https://json-schema.org/draft/2020-12/schema"));
        m.insert("$id".into(), json!("https://snakec.dev/schema/design.json"));
        m.insert("title".into(), json!("snakec design"));
    }
    root
}

fn table_schema(fields: &[Field]) -> Value {
    let mut props = Map::new();
    let mut required = Vec::new();
    for f in fields {
        let mut s = ty_schema(&f.ty);
        if let Value::Object(m) = &mut s {
            m.insert("description".into(), json!(f.doc));
            if let Presence::Default(lit) = f.presence {
                if let Ok(v) = toml::from_str::<toml::Table>(&format!("v = {lit}")) {
                    if let Ok(j) = serde_json::to_value(&v["v"]) {
                        m.insert("default".into(), j);
                    }
                }
            }
        }
        if matches!(f.presence, Presence::Required) {
            required.push(json!(f.name));
        }
        props.insert(f.name.into(), s);
    }
    json!({"type": "object", "properties": props, "required": required, "additionalProperties": false})
}

fn quantity_pattern() -> &'static str {
    r"^\s*[+-]?[0-9][0-9_]*(\.[0-9_]*)?([eE][+-]?[0-9]+)?\s*[^\s0-9].*$"
}

fn ty_schema(ty: &Ty) -> Value {
    match ty {
        Ty::Int { min, max } => json!({"type": "integer", "minimum": min, "maximum": max}),
        Ty::Num(r) => {
            let mut m = Map::new();
            m.insert("type".into(), json!("number"));
            bounds(&mut m, r);
            Value::Object(m)
        }
        Ty::Qty(dim, _) => json!({
            "type": "string",
            "pattern": quantity_pattern(),
            "x-unit": dim.si_unit(),
            "examples": [format!("1 {}", dim.example_unit())],
        }),
        Ty::Str => json!({"type": "string"}),
        Ty::Enum(words) => json!({"type": "string", "enum": words}),
        Ty::Bool => json!({"type": "boolean"}),
        Ty::List { item, min, max } => {
            json!({"type": "array", "items": ty_schema(item), "minItems": min, "maxItems": max})
        }
        Ty::Table(fields) => table_schema(fields),
        Ty::Tables(fields) => json!({"type": "array", "items": table_schema(fields)}),
        Ty::Map(value) => json!({"type": "object", "additionalProperties": ty_schema(value)}),
        Ty::Routing => json!({"oneOf": [
            {"const": "auto"},
            {"type": "array", "items": {"type": "array", "items": {"type": "integer", "minimum": 1, "maximum": 16}}}
        ]}),
        Ty::Pin => json!({"oneOf": [
            {"type": "integer", "minimum": 0, "maximum": 69},
            {"type": "string", "pattern": "^A([0-9]|1[0-5])$"}
        ]}),
        Ty::Chamber => json!({"type": "string", "pattern": "^(left|right)-(proximal|distal|[1-8])$"}),
    }
}

fn bounds(m: &mut Map<String, Value>, r: &Range) {
    if r.lo.is_finite() {
        m.insert(if r.lo_open { "exclusiveMinimum" } else { "minimum" }.into(), json!(r.lo));
    }
    if r.hi.is_finite() {
        m.insert(if r.hi_open { "exclusiveMaximum" } else { "maximum" }.into(), json!(r.hi));
    }
}

/// The Markdown field reference, one section per table.
pub fn markdown_reference() -> String {
    let mut out = String::new();
    section(&mut out, DESIGN, "");
    out
}

/// A field's type in words, as the Markdown reference and `sweep --list-fields` show it.
pub fn type_words(ty: &Ty) -> String {
    match ty {
        Ty::Int { min, max } => format!("integer {min}..{max}"),
        Ty::Num(r) => format!("number {}", range_words(r, Dim::NONE)),
        Ty::Qty(dim, r) => format!("{} ({}) {}", dim.describe(), dim.example_unit(), range_words(r, *dim)),
        Ty::Str => "string".into(),
        Ty::Enum(words) => words.iter().map(|w| format!("`\"{w}\"`")).collect::<Vec<_>>().join(" \\| "),
        Ty::Bool => "boolean".into(),
        Ty::List { item, min, max } => format!("list of {} ({min}..{max} items)", type_words(item)),
        Ty::Table(_) => "table".into(),
        Ty::Tables(_) => "list of tables".into(),
        Ty::Map(_) => "table of named tables".into(),
        Ty::Routing => "`\"auto\"` or list of rows of path numbers".into(),
        Ty::Pin => "pin (`13`, `\"A0\"`)".into(),
        Ty::Chamber => "chamber position (`\"left-proximal\"`, `\"right-2\"`)".into(),
    }
}

fn range_words(r: &Range, dim: Dim) -> String {
    let unit = dim.example_unit();
    let scale = super::units::parse_quantity(&format!("1 {unit}")).map(|q| q.si).unwrap_or(1.0);
    let show = |v: f64| {
        if v.is_infinite() {
            "∞".to_string()
        } else {
            let s = format!("{:.4}", v / scale);
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        }
    };
    if !r.lo.is_finite() && !r.hi.is_finite() {
        return String::new();
    }
    format!(
        "in {}{}, {}{}",
        if r.lo_open { "(" } else { "[" },
        show(r.lo),
        show(r.hi),
        if r.hi_open { ")" } else { "]" }
    )
}

fn section(out: &mut String, fields: &[Field], path: &str) {
    if !path.is_empty() {
        out.push_str(&format!("\n### `[{path}]`\n\n"));
    }
    out.push_str("| field | type | default | meaning |\n|---|---|---|---|\n");
    for f in fields {
        let default = match f.presence {
            Presence::Required => "**required**".to_string(),
            Presence::Optional => "optional".to_string(),
            Presence::Default(lit) => format!("`{}`", lit.replace('|', "\\|")),
        };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            f.name,
            type_words(&f.ty),
            default,
            f.doc.replace('|', "\\|")
        ));
    }
    for f in fields {
        let p = if path.is_empty() { f.name.to_string() } else { format!("{path}.{}", f.name) };
        match &f.ty {
            Ty::Table(sub) => section(out, sub, &p),
            Ty::Tables(sub) => section(out, sub, &format!("[{p}]")),
            Ty::Map(Ty::Table(sub)) => section(out, sub, &format!("{p}.<name>")),
            _ => {}
        }
    }
}
