//! The songs a batch dances, from its inputs: song files, folders searched
//! (with their subfolders) for song files, and text files listing songs or
//! folders one a line.
//!
//! A song is known by its extension ([`SONG_EXTENSIONS`]), so a song that
//! is named but missing or broken is still a song: it fails when danced,
//! and the batch records why. Each song also gets its place in the output
//! folder ([`SongFile::place`]): its path under the folder it was found in, or
//! for a song named directly, its path as named when that is relative and
//! stays below where it starts (`a/b.mp3`), else its file name.

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

use super::BatchError;

pub use crate::audio::SONG_EXTENSIONS;

/// A song to dance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SongFile {
    /// The song file.
    pub path: PathBuf,
    /// Where its dance goes under the output folder, without an extension:
    /// `a/b` for `a/b.mp3` found in a folder.
    pub place: PathBuf,
}

/// The song extensions as a message lists them: `.wav, .mp3, ...`.
pub fn extensions() -> String {
    SONG_EXTENSIONS.map(|e| format!(".{e}")).join(", ")
}

pub use crate::audio::is_song;

/// The songs of `inputs`, in their order (each folder's songs sorted by
/// path), each song once however often it is named. Fails on an input that
/// is not there (unless it names a song), cannot be searched or read, or
/// holds no song at all.
pub fn find_songs(inputs: &[PathBuf]) -> Result<Vec<SongFile>, BatchError> {
    let mut found = Found::default();
    for input in inputs {
        found.input(input)?;
    }
    if found.songs.is_empty() {
        let names: Vec<String> = inputs.iter().map(|p| p.display().to_string()).collect();
        return Err(BatchError::NoSongs(names.join(", ")));
    }
    Ok(found.songs)
}

/// The songs found so far, and the files they are (to name each once).
#[derive(Default)]
struct Found {
    songs: Vec<SongFile>,
    seen: HashSet<PathBuf>,
}

impl Found {
    /// Adds an input named on the command line.
    fn input(&mut self, input: &Path) -> Result<(), BatchError> {
        if input.is_dir() {
            self.folder(input)
        } else if is_song(input) {
            self.add(input.to_path_buf(), named_place(input));
            Ok(())
        } else if input.is_file() {
            self.list(input)
        } else if input.exists() {
            Err(BatchError::NotAnInput(input.to_path_buf()))
        } else {
            Err(BatchError::Missing(input.to_path_buf()))
        }
    }

    /// Adds the songs of a text file, one path a line (relative to the
    /// file's folder); blank lines and lines starting with `#` are left
    /// out, as in an M3U playlist.
    fn list(&mut self, list: &Path) -> Result<(), BatchError> {
        let text = std::fs::read_to_string(list).map_err(|error| match error.kind() {
            std::io::ErrorKind::InvalidData => BatchError::NotAnInput(list.to_path_buf()),
            _ => BatchError::Input {
                path: list.to_path_buf(),
                error,
            },
        })?;
        let base = list.parent().unwrap_or(Path::new(""));
        for (i, line) in text.lines().enumerate() {
            let entry = line.trim();
            if entry.is_empty() || entry.starts_with('#') {
                continue;
            }
            let written = Path::new(entry);
            let path = base.join(written);
            if path.is_dir() {
                self.folder(&path)?;
            } else if is_song(written) {
                self.add(path, named_place(written));
            } else {
                return Err(BatchError::ListEntry {
                    list: list.to_path_buf(),
                    line: i + 1,
                    entry: entry.to_string(),
                });
            }
        }
        Ok(())
    }

    /// Adds the songs in a folder and its subfolders, sorted by path;
    /// hidden files and folders (`.name`) are left out.
    fn folder(&mut self, folder: &Path) -> Result<(), BatchError> {
        let walk = walkdir::WalkDir::new(folder)
            .follow_links(true)
            .sort_by_file_name()
            .into_iter()
            .filter_entry(|e| e.depth() == 0 || !e.file_name().to_string_lossy().starts_with('.'));
        for entry in walk {
            let entry = entry.map_err(|e| BatchError::Input {
                path: e.path().unwrap_or(folder).to_path_buf(),
                error: e.into(),
            })?;
            let path = entry.path();
            if entry.file_type().is_file() && is_song(path) {
                let below = path.strip_prefix(folder).unwrap_or(path);
                self.add(path.to_path_buf(), below.with_extension(""));
            }
        }
        Ok(())
    }

    /// Adds a song unless it is one already added.
    fn add(&mut self, path: PathBuf, place: PathBuf) {
        let key = path.canonicalize().unwrap_or_else(|_| path.clone());
        if self.seen.insert(key) {
            self.songs.push(SongFile { path, place });
        }
    }
}

/// The place of a song named directly: its path as named, without its
/// extension and `.` parts, when it is relative and stays below where it
/// starts; else its file name alone.
fn named_place(path: &Path) -> PathBuf {
    let parts: Option<PathBuf> = path
        .components()
        .filter(|c| *c != Component::CurDir)
        .map(|c| match c {
            Component::Normal(part) => Some(part),
            _ => None,
        })
        .collect();
    parts
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from(path.file_name().unwrap_or(path.as_os_str())))
        .with_extension("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn songs_are_known_by_their_extension() {
        assert!(is_song(Path::new("a/b.MP3")));
        assert!(is_song(Path::new("b.flac")));
        assert!(!is_song(Path::new("b.txt")));
        assert!(!is_song(Path::new("mp3")));
    }

    #[test]
    fn a_named_song_keeps_its_relative_path() {
        assert_eq!(named_place(Path::new("./a/b.mp3")), Path::new("a/b"));
        assert_eq!(named_place(Path::new("b.c.wav")), Path::new("b.c"));
        assert_eq!(named_place(Path::new("/music/a/b.mp3")), Path::new("b"));
        assert_eq!(named_place(Path::new("../a/b.mp3")), Path::new("b"));
    }
}
