//! `snakec explain CODE`: the long explanation of a diagnostic code.

use super::{usage_error, Exit};
use snakec_core::diag::Code;

#[derive(clap::Args, Debug)]
pub struct ExplainArgs {
    /// A code such as E0004, or its name such as missing-unit
    pub code: String,
}

pub fn run(a: ExplainArgs) -> Exit {
    match Code::parse(&a.code) {
        Some(c) => {
            println!("{} ({})\n\n{}", c.as_str(), c.name(), c.explanation());
            Exit::Ok
        }
        None => {
            let known: Vec<&str> = Code::ALL.iter().map(|c| c.as_str()).collect();
            usage_error(format!("unknown code `{}`; known codes: {}", a.code, known.join(", ")))
        }
    }
}
