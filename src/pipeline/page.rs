//! A dance's web page ([`crate::export::html`]): the mannequin's glTF and
//! the song it dances to, with the song's tags, the style, tempo and bar
//! grid, and what the page's BVH download needs.

use std::io::Read;
use std::path::Path;

use crate::audio::{self, tags};
use crate::export::html::{self, BarGrid, BvhDownload, Embed, Info};
use crate::export::{ExportError, File, gltf};
use crate::features::FPS;
use crate::skeleton::Bone;

use super::Dance;

impl Dance {
    /// The page for `path`: one HTML file that plays the dance with its
    /// song. Reads the song again (it is embedded whole; the dance may be
    /// an excerpt of it, which the page starts at).
    pub(super) fn page(&self, path: &Path) -> Result<File, ExportError> {
        let song = read_song(&self.song)?;
        let glb = gltf::glb(&self.armature, &self.clip, &self.meta)?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "dance".into());
        let tags = tags::read(&self.song);
        let start = self.meta.audio_offset;
        let info = Info {
            title: tags.title,
            artist: tags.artist,
            song: self.meta.song.clone(),
            style: Some(self.style.name().to_string()),
            tempo: self.tempo,
            engine: Some(self.engine.name().to_string()),
            seed: Some(self.seed),
            fps: self.clip.fps,
            audio_offset: start,
            bars: Some(BarGrid {
                beats: self.bars.beats.iter().map(|f| start + f / FPS).collect(),
                beats_per_bar: self.bars.beats_per_bar,
            }),
            bvh: Some(BvhDownload {
                name: format!("{stem}.bvh"),
                leaves: Bone::ALL
                    .into_iter()
                    .filter(|b| b.is_leaf())
                    .map(|b| (b.name().to_string(), self.armature.tail(b).y))
                    .collect(),
            }),
        };
        let glb_name = format!("{stem}.glb");
        let song_name = self.meta.song.clone().unwrap_or_else(|| "song".into());
        let bytes = html::page(&html::Page {
            info: &info,
            model: Embed {
                name: &glb_name,
                media_type: "model/gltf-binary",
                bytes: &glb,
            },
            song: Some(Embed {
                name: &song_name,
                media_type: audio::media_type(&self.song).unwrap_or("application/octet-stream"),
                bytes: &song,
            }),
        })?;
        Ok(File {
            path: path.to_path_buf(),
            bytes,
        })
    }
}

/// The song file's bytes, refused past [`html::MAX_EMBED`] before they are
/// read (and if the file grows while it is read).
fn read_song(path: &Path) -> Result<Vec<u8>, ExportError> {
    let err = |source| ExportError::Input {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(err)?;
    let too_large = |size: usize| ExportError::TooLarge {
        name: path.display().to_string(),
        size,
        max: html::MAX_EMBED,
    };
    let size = file.metadata().map_err(err)?.len();
    if size > html::MAX_EMBED as u64 {
        return Err(too_large(usize::try_from(size).unwrap_or(usize::MAX)));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(html::MAX_EMBED as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(err)?;
    if bytes.len() > html::MAX_EMBED {
        return Err(too_large(bytes.len()));
    }
    Ok(bytes)
}
