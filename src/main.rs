//! kiln: axial mixing in rotating cylinders. This binary is the command
//! line only: each command parses its flags, calls the library crates
//! (kiln-dem, kiln-pde, kiln-fits, kiln-pipeline) and prints; `error` maps
//! every crate's error to an exit code.
#![warn(missing_docs)]

mod cli;
mod cmd;
mod error;
mod progress;

use clap::Parser;

fn main() {
    // Like other command-line tools, end quietly when the reader of the
    // output goes away (`kiln bench dem --json | head -c 10`) instead of
    // panicking on the broken pipe.
    #[cfg(unix)]
    // SAFETY: at the start of main, before any other thread exists;
    // SIG_DFL is a valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = cli::Cli::parse();
    if let Err(e) = cli::run(cli) {
        eprintln!("kiln: error: {:#}", e.error);
        std::process::exit(e.code);
    }
}
