//! The `aibo-nav` command line: see `aibo-nav --help`.

fn main() -> std::process::ExitCode {
    aibo_nav::cli::main()
}
