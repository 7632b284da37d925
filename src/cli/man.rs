//! `snakec man [-o DIR]`: writes the man pages (clap_mangen), `snakec.1` and
//! `snakec-<subcommand>.1`, e.g. into ~/.local/share/man/man1.

use super::{usage_error, Exit};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ManArgs {
    /// Folder for the pages (default: the current folder)
    #[arg(short = 'o', long = "out", default_value = ".")]
    pub out: PathBuf,
}

pub fn run(a: ManArgs) -> Exit {
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        return usage_error(format!("cannot create {}: {e}", a.out.display()));
    }
    let cmd = super::command();
    let mut pages = vec![("snakec".to_string(), cmd.clone())];
    for sub in cmd.get_subcommands() {
        // Each subcommand's page carries the full name, as `man snakec-sweep` finds it.
        let name = format!("snakec-{}", sub.get_name());
        pages.push((name.clone(), sub.clone().name(name)));
    }
    for (name, page) in pages {
        let mut roff = Vec::new();
        if let Err(e) = clap_mangen::Man::new(page).render(&mut roff) {
            return usage_error(format!("cannot render the man page {name}: {e}"));
        }
        let path = a.out.join(format!("{name}.1"));
        if let Err(e) = std::fs::write(&path, roff) {
            return usage_error(format!("cannot write {}: {e}", path.display()));
        }
    }
    eprintln!("wrote {} man pages to {}", cmd.get_subcommands().count() + 1, a.out.display());
    Exit::Ok
}
