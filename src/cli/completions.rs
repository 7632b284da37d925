//! `snakec completions SHELL`: a completion script on stdout (clap_complete), e.g.
//! `snakec completions bash > ~/.local/share/bash-completion/completions/snakec`.

use super::Exit;

#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// The shell to complete for
    pub shell: clap_complete::Shell,
}

pub fn run(a: CompletionsArgs) -> Exit {
    let mut cmd = super::command();
    clap_complete::generate(a.shell, &mut cmd, "snakec", &mut std::io::stdout());
    Exit::Ok
}
