//! `snakec check FILE...`: validate designs and print every diagnostic.

use super::{load_sources, print_diagnostics, usage_error, DesignOpts, Exit};
use snakec_core::diag::{has_errors, render};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Design files
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output format
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    #[command(flatten)]
    pub design: DesignOpts,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Text,
    Json,
}

pub fn run(a: CheckArgs) -> Exit {
    let mut exit = Exit::Ok;
    let mut json_items = Vec::new();
    for path in &a.files {
        let (sources, file, overrides) = match load_sources(path, &a.design) {
            Ok(x) => x,
            Err(e) => return usage_error(e),
        };
        // Every check runs in `load`; instantiating cannot add a diagnostic, so `check`
        // stops there and skips the models' predictions (the serpentine run).
        let (_, diags) = snakec_core::design::load(&sources, file, &overrides);
        if has_errors(&diags) {
            exit = Exit::DesignErrors;
        }
        match a.format {
            Format::Text => {
                print_diagnostics(&sources, &diags);
                if has_errors(&diags) {
                    eprintln!("{}: {}", path.display(), render::summary(&diags));
                } else {
                    eprintln!("{}: ok ({})", path.display(), render::summary(&diags));
                }
            }
            Format::Json => {
                let v: serde_json::Value =
                    serde_json::from_str(&render::json(&sources, &diags)).unwrap_or(serde_json::Value::Null);
                json_items.push(serde_json::json!({"file": path.display().to_string(), "diagnostics": v}));
            }
        }
    }
    if a.format == Format::Json {
        println!("{}", serde_json::to_string_pretty(&json_items).unwrap_or_else(|_| "[]".into()));
    }
    exit
}
