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

    /// A short WAV with a LIST INFO chunk naming its title and artist.
    fn wav_with_info(title: &str, artist: &str) -> Vec<u8> {
        let mut info = b"INFO".to_vec();
        for (id, text) in [(b"INAM", title), (b"IART", artist)] {
            let mut value = text.as_bytes().to_vec();
            value.push(0);
            if value.len() % 2 == 1 {
                value.push(0);
            }
            info.extend_from_slice(id);
            info.extend_from_slice(&(value.len() as u32).to_le_bytes());
            info.extend_from_slice(&value);
        }
        let samples = vec![0u8; 2 * 2205];
        let mut fmt = Vec::new();
        fmt.extend_from_slice(&1u16.to_le_bytes()); // PCM
        fmt.extend_from_slice(&1u16.to_le_bytes()); // mono
        fmt.extend_from_slice(&22_050u32.to_le_bytes());
        fmt.extend_from_slice(&44_100u32.to_le_bytes());
        fmt.extend_from_slice(&2u16.to_le_bytes());
        fmt.extend_from_slice(&16u16.to_le_bytes());
        let mut body = b"WAVE".to_vec();
        for (id, chunk) in [(b"fmt ", &fmt), (b"LIST", &info), (b"data", &samples)] {
            body.extend_from_slice(id);
            body.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
            body.extend_from_slice(chunk);
        }
        let mut out = b"RIFF".to_vec();
        out.extend_from_slice(&(body.len() as u32).to_le_bytes());
        out.extend_from_slice(&body);
        out
    }

    #[test]
    fn reads_a_wav_files_info_tags() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("song.wav");
        std::fs::write(&path, wav_with_info("A <b>title</b>", "Someone\u{7}")).unwrap();
        let tags = read(&path);
        assert_eq!(tags.title.as_deref(), Some("A <b>title</b>"));
        assert_eq!(tags.artist.as_deref(), Some("Someone"));
        assert_eq!(tags.album, None);
    }

    #[test]
    fn no_file_no_tags() {
        assert_eq!(read(Path::new("/nonexistent/song.mp3")), Tags::default());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("noise.mp3");
        std::fs::write(&path, b"not a song at all").unwrap();
        assert_eq!(read(&path), Tags::default());
    }

    #[test]
    fn long_tags_are_cut() {
        let long = "x".repeat(1000);
        assert_eq!(clean(&long).unwrap().chars().count(), MAX_CHARS);
        assert_eq!(clean(" \t "), None);
    }
}
