//! `snakec schema`: the JSON Schema of the design language, or `--markdown` for the
//! field reference that docs/design-language.md embeds.

use super::Exit;
use snakec_core::design::schema;

#[derive(clap::Args, Debug)]
pub struct SchemaArgs {
    /// Print the Markdown field reference instead of the JSON Schema
    #[arg(long)]
    pub markdown: bool,
}

pub fn run(a: SchemaArgs) -> Exit {
    if a.markdown {
        print!("{}", schema::markdown_reference());
    } else {
        println!("{}", serde_json::to_string_pretty(&schema::json_schema()).unwrap_or_default());
    }
    Exit::Ok
}
