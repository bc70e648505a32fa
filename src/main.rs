use clap::Parser;

fn main() {
    let cli = kiln::cli::Cli::parse();
    if let Err(e) = kiln::cli::run(cli) {
        eprintln!("kiln: error: {:#}", e.error);
        std::process::exit(e.code);
    }
}
