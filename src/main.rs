//! The `snakec` binary: parse the arguments, run the command, map the outcome to an exit
//! code (0 ok, 1 design errors, 2 usage or I/O).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::parse();
    ExitCode::from(cli::run(args) as u8)
}
