//! Rendering diagnostics: rustc-style text for people, JSON for tools.
//!
//! Text goes through codespan-reporting with ASCII characters and no colour, so that the
//! output is the same on every terminal and can be compared in snapshot tests.

use super::{Diagnostic, Severity, Sources};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use serde::Serialize;

/// Renders diagnostics as text, one after another, followed by a summary line.
pub fn text(sources: &Sources, diags: &[Diagnostic]) -> String {
    let mut files = SimpleFiles::new();
    for id in 0..sources.len() {
        files.add(sources.name(id).to_string(), sources.text(id).to_string());
    }
    let config = term::Config { chars: term::Chars::ascii(), ..Default::default() };
    let mut out = String::new();
    for d in diags {
        let mut c = match d.severity {
            Severity::Error => cs::Diagnostic::error(),
            Severity::Warning => cs::Diagnostic::warning(),
        }
        .with_code(d.code.as_str())
        .with_message(&d.message);
        let mut labels = Vec::new();
        if let Some(span) = &d.span {
            labels.push(cs::Label::primary(span.file, span.range.clone()).with_message(&d.label));
        }
        for l in &d.labels {
            labels.push(cs::Label::secondary(l.span.file, l.span.range.clone()).with_message(&l.message));
        }
        c = c.with_labels(labels);
        c = c.with_notes(d.hints.iter().map(|h| format!("help: {h}")).collect());
        match term::emit_into_string(&config, &files, &c) {
            Ok(s) => out.push_str(&s),
            // A span past the end of its file is a bug; still show the message.
            Err(_) => out.push_str(&format!("error[{}]: {}\n", d.code.as_str(), d.message)),
        }
    }
    out
}

/// A one-line count, e.g. "2 errors, 1 warning".
pub fn summary(diags: &[Diagnostic]) -> String {
    let e = diags.iter().filter(|d| d.severity == Severity::Error).count();
    let w = diags.len() - e;
    let plural = |n: usize, s: &str| format!("{n} {s}{}", if n == 1 { "" } else { "s" });
    format!("{}, {}", plural(e, "error"), plural(w, "warning"))
}

#[derive(Serialize)]
struct JsonDiag<'a> {
    severity: &'static str,
    code: &'static str,
    name: &'static str,
    message: &'a str,
    file: Option<&'a str>,
    line: Option<usize>,
    column: Option<usize>,
    end_line: Option<usize>,
    end_column: Option<usize>,
    label: &'a str,
    hints: &'a [String],
}

/// Renders diagnostics as a JSON array, for editors and scripts.
pub fn json(sources: &Sources, diags: &[Diagnostic]) -> String {
    let items: Vec<JsonDiag> = diags
        .iter()
        .map(|d| {
            let (file, start, end) = match &d.span {
                Some(s) => (
                    Some(sources.name(s.file)),
                    Some(sources.line_col(s.file, s.range.start)),
                    Some(sources.line_col(s.file, s.range.end)),
                ),
                None => (None, None, None),
            };
            JsonDiag {
                severity: match d.severity {
                    Severity::Error => "error",
                    Severity::Warning => "warning",
                },
                code: d.code.as_str(),
                name: d.code.name(),
                message: &d.message,
                file,
                line: start.map(|p| p.0),
                column: start.map(|p| p.1),
                end_line: end.map(|p| p.0),
                end_column: end.map(|p| p.1),
                label: &d.label,
                hints: &d.hints,
            }
        })
        .collect();
    serde_json::to_string_pretty(&items).unwrap_or_else(|_| "[]".into())
}
