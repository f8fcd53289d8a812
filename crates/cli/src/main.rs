use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match bhf_cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return usage_error(&err),
    };
    match bhf_cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", bhf_cli::one_line(&err));
            ExitCode::FAILURE
        }
    }
}

/// `--help` and `--version` as clap prints them; a usage error on one line (clap's own runs
/// to several, with a usage block), with clap's exit code 2.
fn usage_error(err: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = err.print();
        return ExitCode::from(if err.use_stderr() { 2 } else { 0 });
    }
    let text = err.render().to_string();
    let first = text.lines().next().unwrap_or("invalid arguments");
    eprintln!("{first} (see bhf --help)");
    ExitCode::from(2)
}
