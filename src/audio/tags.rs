//! A song's tags (title, artist, album), as its file gives them: ID3 in
//! MP3, Vorbis comments in OGG and FLAC, the INFO list in WAV, iTunes atoms
//! in MP4. Tags are whatever the file says, so they are text to show, never
//! markup; the longest kept is [`MAX_CHARS`] characters.

use std::fs::File;
use std::path::Path;

use symphonia::core::formats::FormatOptions;
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::{Limit, MetadataOptions, MetadataRevision, StandardTagKey};
use symphonia::core::probe::Hint;

/// The longest tag kept, in characters (longer ones are cut).
pub const MAX_CHARS: usize = 200;

/// The tags a page or a summary shows.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Tags {
    /// The track's title.
    pub title: Option<String>,
    /// The artist.
    pub artist: Option<String>,
    /// The album.
    pub album: Option<String>,
}

/// The tags of the song at `path`; none where the file has none or cannot
/// be read (tags are a nicety: the song itself is read by [`super::load`]).
pub fn read(path: &Path) -> Tags {
    let Ok(file) = File::open(path) else {
        return Tags::default();
    };
    let stream = MediaSourceStream::new(Box::new(file), Default::default());
    let mut hint = Hint::new();
    if let Some(ext) = path.extension().and_then(|e| e.to_str()) {
        hint.with_extension(ext);
    }
    let options = MetadataOptions {
        limit_metadata_bytes: Limit::Maximum(64 << 10),
        limit_visual_bytes: Limit::Maximum(0),
    };
    let Ok(mut probed) =
        symphonia::default::get_probe().format(&hint, stream, &FormatOptions::default(), &options)
    else {
        return Tags::default();
    };
    let mut tags = Tags::default();
    // Tags before the stream (ID3v2), then the container's own.
    if let Some(mut metadata) = probed.metadata.get()
        && let Some(revision) = metadata.skip_to_latest()
    {
        fill(&mut tags, revision);
    }
    if let Some(revision) = probed.format.metadata().skip_to_latest() {
        fill(&mut tags, revision);
    }
    tags
}

/// Takes the title, artist and album of `revision` where `tags` has none.
fn fill(tags: &mut Tags, revision: &MetadataRevision) {
    for tag in revision.tags() {
        let slot = match tag.std_key {
            Some(StandardTagKey::TrackTitle) => &mut tags.title,
            Some(StandardTagKey::Artist) => &mut tags.artist,
            Some(StandardTagKey::Album) => &mut tags.album,
            _ => continue,
        };
        if slot.is_none() {
            *slot = clean(&tag.value.to_string());
        }
    }
}

/// A tag's text without control characters and surrounding space, cut to
/// [`MAX_CHARS`]; none when nothing is left.
fn clean(text: &str) -> Option<String> {
    let text: String = text
        .chars()
        .filter(|c| !c.is_control())
        .take(MAX_CHARS)
        .collect();
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_file_no_tags() {
        assert_eq!(read(Path::new("/nonexistent/song.mp3")), Tags::default());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("noise.mp3");
        std::fs::write(&path, b"not a song at all").unwrap();
        assert_eq!(read(&path), Tags::default());
    }

    #[test]
    fn long_tags_are_cut_and_control_characters_dropped() {
        let long = "x".repeat(1000);
        assert_eq!(clean(&long).unwrap().chars().count(), MAX_CHARS);
        assert_eq!(clean(" \t "), None);
        assert_eq!(clean(" Someone\u{7}\n").as_deref(), Some("Someone"));
    }
}
