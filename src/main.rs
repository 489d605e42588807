//! The `shaken` command line: a thin layer over the library.

mod cli;

use clap::Parser;

/// Huge pages for large blocks: the EDMD layer runs faster (see `shaken::memory`).
#[global_allocator]
static ALLOC: shaken::memory::HugePages = shaken::memory::HugePages;

fn main() -> std::process::ExitCode {
    // End quietly when the reader of stdout goes away (`shaken … | head`), as
    // command-line tools do, instead of panicking on the failed write.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            let top = err.to_string();
            eprintln!("error: {top}");
            // Library errors usually quote their cause already; print only what is new.
            for cause in err.chain().skip(1).map(|c| c.to_string()) {
                if !top.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                }
            }
            std::process::ExitCode::FAILURE
        }
    }
}
