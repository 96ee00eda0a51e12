//! `drillstab`: the command line of the drillstab toolkit.
//!
//! The binary only parses arguments, reads files and prints; all numerics are in the
//! `drillstab` library.

mod args;
mod chart;
mod config;
mod convert;
mod critical;
mod figure;
mod map;
mod report;
mod roots;
mod simulate;
mod sweep;

use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(err) => {
            if is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            let mut msg = err.to_string();
            for cause in err.chain().skip(1) {
                msg.push_str(": ");
                msg.push_str(&cause.to_string());
            }
            let _ = writeln!(std::io::stderr(), "error: {}", msg.replace('\n', " "));
            ExitCode::from(2)
        }
    }
}

fn run(cli: args::Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        args::Command::Roots(a) => roots::run(&a),
        args::Command::Critical(a) => critical::run(&a),
        args::Command::Chart(a) => chart::run(&a),
        args::Command::Figure(a) => figure::run(&a),
        args::Command::Simulate(a) => simulate::run(&a),
        args::Command::Sweep(a) => sweep::run(&a),
        args::Command::Convert(a) => convert::run(&a),
        args::Command::Map(a) => map::run(&a),
    }
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
