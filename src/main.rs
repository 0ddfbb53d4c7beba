//! The `dem2d` command line: parsing and printing only; the work is in the library. Each
//! subcommand is one file of `src/cli/`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
