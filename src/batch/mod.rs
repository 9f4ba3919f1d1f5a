//! A music library in, a folder of dances out: many songs danced on one
//! machine, for the front ends (`dance2gltf batch`, and the Python module
//! that the Ray example drives).
//!
//! - [`songs`]: the songs to dance, from song files, folders searched for
//!   them and text files listing them;
//! - [`plan`]: where each song's dance goes in the output folder, mirroring
//!   the folders the songs were found in;
//! - [`folder`]: the output folder, held by one batch at a time, cleared of
//!   the temporary files a killed run left;
//! - [`run`]: the songs danced a few at once on the rayon pool, each
//!   output written all or nothing, a failing song recorded and the rest
//!   danced;
//! - [`summary`]: one row per song (what was danced, skipped or failed and
//!   why) and the summary table.
//!
//! A song whose output exists is skipped (unless forced), and an output is
//! only ever renamed into place complete, so a batch that was interrupted
//! resumes where it stopped when run again.

pub mod folder;
pub mod plan;
pub mod run;
pub mod songs;
pub mod summary;

use std::path::PathBuf;

pub use folder::OutputFolder;
pub use plan::{Job, plan};
pub use run::{dance_job, run};
pub use songs::{SONG_EXTENSIONS, SongFile, find_songs};
pub use summary::{COLUMNS, Row, Status};

/// Why a batch could not start or could not record its summary (a song
/// that fails is a [`Row`], not an error).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// An input that is not there (and does not name a song).
    #[error("{}: no such song, folder or list", .0.display())]
    Missing(PathBuf),
    /// An input could not be read: a folder that cannot be searched, or a
    /// list that cannot be read.
    #[error("{}: {error}", path.display())]
    Input {
        /// The input.
        path: PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// An input is neither a song, nor a folder, nor a text file.
    #[error(
        "{}: not a song ({}), a folder or a text file listing songs",
        .0.display(),
        songs::extensions()
    )]
    NotAnInput(PathBuf),
    /// A line of a song list names neither a song nor a folder.
    #[error(
        "{}, line {line}: {entry} is not a song ({}) or a folder",
        list.display(),
        songs::extensions()
    )]
    ListEntry {
        /// The list.
        list: PathBuf,
        /// The line, counted from 1.
        line: usize,
        /// What the line says.
        entry: String,
    },
    /// The inputs hold no song at all.
    #[error("no songs found in {0}")]
    NoSongs(String),
    /// The output folder cannot be made, locked or cleared.
    #[error("output folder {}: {error}", path.display())]
    Output {
        /// The folder (or the file in it) that failed.
        path: PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// Another batch holds the output folder.
    #[error(
        "output folder {}: another dance2gltf batch is writing into it",
        .0.display()
    )]
    Busy(PathBuf),
    /// The summary table could not be written.
    #[error("summary {}: {reason}", path.display())]
    Summary {
        /// Where it was to go.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}
