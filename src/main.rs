//! The `probsynth` binary: runs the command line and turns an error into a message and an
//! exit status (1 for a user error, 2 for a limit that ended the run). `process::exit` is
//! called here and nowhere else.

fn main() {
    match probsynth::cli::run(std::env::args_os()) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.exit_code());
        }
    }
}
