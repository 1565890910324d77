//! The `aibo-nav` command line: see `aibo-nav --help`.

fn main() -> std::process::ExitCode {
    // SAFETY: the first statement of `main`, before any thread starts.
    unsafe { aibo_nav::render::quiet_device_selection_layer() };
    aibo_nav::cli::main()
}
