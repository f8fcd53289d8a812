use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = bhf_cli::Cli::parse();
    match bhf_cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", bhf_cli::one_line(&err));
            ExitCode::FAILURE
        }
    }
}
