//! Where each song's dance goes: the output folder with the song's place
//! ([`super::SongFile::place`]) under it and the format's extension, so the
//! output folder mirrors the folders the songs came from.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::SongFile;

/// One song of a batch and its output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Job {
    /// The song file.
    pub song: PathBuf,
    /// The dance's file (for `.gltf`, its `.bin` goes beside it).
    pub out: PathBuf,
    /// An earlier song of the batch with the same output (`a.mp3` and
    /// `a.wav` in one folder): this one is not danced, so that neither
    /// dance replaces the other.
    pub same_output_as: Option<PathBuf>,
}

impl Job {
    /// Why the song cannot be danced before it is tried: it shares its
    /// output with an earlier song.
    pub fn conflict(&self) -> Option<String> {
        self.same_output_as.as_ref().map(|other| {
            format!(
                "{}: its dance would be written to {}, as {}'s is; rename one of them",
                self.song.display(),
                self.out.display(),
                other.display()
            )
        })
    }

    /// Whether the job's dance is there already, so a batch that resumes
    /// can skip it: its output exists (a `.gltf` is renamed into place
    /// after its `.bin`, so it existing means both do) and is its own, not
    /// that of an earlier song with the same output.
    pub fn is_done(&self) -> bool {
        self.same_output_as.is_none() && self.out.is_file()
    }
}

/// The jobs of `songs`, in their order, writing files with the extension
/// `extension` (a [`crate::export::Format`]'s, or a character's) under `out_dir`.
pub fn plan(songs: &[SongFile], out_dir: &Path, extension: &str) -> Vec<Job> {
    let mut first: HashMap<PathBuf, &Path> = HashMap::new();
    songs
        .iter()
        .map(|song| {
            let mut name = OsString::from(out_dir.join(&song.place));
            name.push(".");
            name.push(extension);
            let out = PathBuf::from(name);
            let earlier = first.entry(out.clone()).or_insert(&song.path);
            Job {
                song: song.path.clone(),
                same_output_as: (*earlier != song.path).then(|| earlier.to_path_buf()),
                out,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::Format;

    fn song(path: &str, place: &str) -> SongFile {
        SongFile {
            path: path.into(),
            place: place.into(),
        }
    }

    #[test]
    fn outputs_mirror_the_places_and_clashes_are_marked() {
        let songs = [
            song("m/a/b.mp3", "a/b"),
            song("m/c.d.wav", "c.d"),
            song("m/a/b.flac", "a/b"),
        ];
        let jobs = plan(&songs, Path::new("out"), Format::Gltf.extension());
        assert_eq!(jobs[0].out, Path::new("out/a/b.gltf"));
        assert_eq!(jobs[1].out, Path::new("out/c.d.gltf"));
        assert_eq!(jobs[0].same_output_as, None);
        assert_eq!(
            jobs[2].same_output_as.as_deref(),
            Some(Path::new("m/a/b.mp3"))
        );
        assert!(jobs[2].conflict().unwrap().contains("rename one of them"));
    }
}
