//! The `dance2gltf` command line; see [`dance2gltf::cli`].

fn main() -> std::process::ExitCode {
    dance2gltf::cli::main()
}
