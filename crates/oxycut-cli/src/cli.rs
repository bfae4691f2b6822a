//! Argument parsing: a bad argument is one line on stderr, not the whole usage text.

use std::process::ExitCode;

/// Parses the command line; on `--help`/`--version` prints them and returns success, on an
/// error prints one line naming the argument and the problem and returns exit code 2.
pub fn parse<T: clap::Parser>() -> Result<T, ExitCode> {
    T::try_parse().map_err(|e| {
        if !e.use_stderr() {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        let text = e.to_string();
        let message: Vec<&str> = text
            .lines()
            .take_while(|l| !l.starts_with("Usage:"))
            .map(str::trim)
            .filter(|l| {
                !l.is_empty() && !l.starts_with("tip:") && !l.starts_with("For more information")
            })
            .collect();
        eprintln!("{} (see --help)", message.join(" "));
        ExitCode::from(2)
    })
}
