//! `dance2gltf features SONG [-o OUT]`.

use std::path::PathBuf;

/// Arguments of `dance2gltf features`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The song to analyse (wav, mp3, flac, ogg).
    pub song: PathBuf,
    /// Where to write the frames x features matrix (.npy or .csv).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("not built yet")
}
