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
    eprintln!(
        "{} (see bhf --help)",
        one_line_usage(&err.render().to_string())
    );
    ExitCode::from(2)
}

/// clap's usage error on one line: its first line, with what the lines below it name (the
/// missing arguments, a similar subcommand or value) but not the usage block.
fn one_line_usage(text: &str) -> String {
    let mut lines = text.lines();
    let mut line = lines.next().unwrap_or("invalid arguments").to_string();
    for more in lines {
        let more = more.trim();
        if more.starts_with("Usage:") || more.starts_with("For more information") {
            break;
        }
        if more.is_empty() {
            continue;
        }
        line.push_str(if line.ends_with(':') { " " } else { "; " });
        line.push_str(more);
    }
    line
}
