//! The `dance2gltf` command line; see [`dance2gltf::cli`].

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`dance2gltf
    // analyze-styles | head`) would panic; with the default action the
    // process ends quietly, as other command-line tools do.
    #[cfg(unix)]
    // SAFETY: setting a signal's action to its default before any thread
    // starts has no preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    dance2gltf::cli::main()
}
