//! Decoding songs and resampling them to the analysis rate.
//!
//! [`load`] is the stage's entry point: any file symphonia can read (WAV, MP3,
//! FLAC, OGG/Vorbis, AAC in MP4) becomes one mono channel at
//! [`SAMPLE_RATE`], the rate librosa analyses at by default.

mod decode;
mod error;
mod resample;
pub mod synth;
pub mod tags;

use std::path::Path;

pub use decode::MonoDecoder;
pub use error::{AudioError, AudioErrorKind};
pub use resample::StreamResampler;

/// The analysis sample rate in Hz (librosa's default `sr`).
pub const SAMPLE_RATE: u32 = 22_050;

/// The file extensions of songs (compared without regard to case): the
/// formats the decoder reads, WAV, MP3, FLAC, OGG/Vorbis and AAC (in MP4 or
/// bare).
pub const SONG_EXTENSIONS: [&str; 8] = ["wav", "mp3", "flac", "ogg", "oga", "m4a", "mp4", "aac"];

/// Whether a path names a song file by its extension ([`SONG_EXTENSIONS`],
/// any case).
pub fn is_song(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SONG_EXTENSIONS.iter().any(|s| s.eq_ignore_ascii_case(e)))
}

/// The media type of a song file, by its extension (for a browser that
/// plays it); `None` for a name that is no song ([`is_song`]).
pub fn media_type(path: &std::path::Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    Some(match ext.as_str() {
        "wav" => "audio/wav",
        "mp3" => "audio/mpeg",
        "flac" => "audio/flac",
        "ogg" | "oga" => "audio/ogg",
        "m4a" | "mp4" => "audio/mp4",
        "aac" => "audio/aac",
        _ => return None,
    })
}

/// The song file beside `path` with the same stem (`take.bvh` finds
/// `take.wav`, `dir/audio` finds `dir/audio.mp3`): the first of
/// [`SONG_EXTENSIONS`], in lower or upper case, that is a file.
pub fn song_beside(path: &std::path::Path) -> Option<std::path::PathBuf> {
    SONG_EXTENSIONS
        .iter()
        .flat_map(|ext| [ext.to_string(), ext.to_ascii_uppercase()])
        .map(|ext| path.with_extension(ext))
        .find(|song| song.is_file())
}

/// A mono song at [`SAMPLE_RATE`], ready for analysis.
#[derive(Debug, Clone)]
pub struct Audio {
    /// Samples at [`SAMPLE_RATE`], nominally within [-1, 1].
    pub samples: Vec<f32>,
    /// The sample rate of the file before resampling, in Hz.
    pub source_rate: u32,
    /// The number of channels in the file (averaged into one).
    pub source_channels: usize,
}

impl Audio {
    /// Wraps samples that are already mono at [`SAMPLE_RATE`] (for generated
    /// signals and tests).
    pub fn from_samples(samples: Vec<f32>) -> Self {
        Self {
            samples,
            source_rate: SAMPLE_RATE,
            source_channels: 1,
        }
    }

    /// The song's length in seconds.
    pub fn duration(&self) -> f64 {
        self.samples.len() as f64 / f64::from(SAMPLE_RATE)
    }
}

/// Decodes `path`, averages its channels to mono and resamples it to
/// [`SAMPLE_RATE`], as `librosa.load(path)` does.
///
/// MP3 is decoded gaplessly: the encoder delay and padding that the LAME/Xing
/// header declares are trimmed, as libsndfile (librosa's decoder) does.
/// Decoding streams through the resampler, so memory holds only the resampled
/// song.
pub fn load(path: &Path) -> Result<Audio, AudioError> {
    load_with(path, |_| {})
}

/// [`load`], calling `progress` with the samples resampled so far as more
/// arrive while decoding is under way, so that analysis can start before it
/// ends. The prefix it sees is final: later samples only extend it.
pub fn load_with(path: &Path, mut progress: impl FnMut(&[f32])) -> Result<Audio, AudioError> {
    let mut decoder = MonoDecoder::open(path)?;
    let source_rate = decoder.sample_rate();
    let mut resampler = StreamResampler::new(source_rate, SAMPLE_RATE)
        .map_err(|reason| AudioError::new(path, AudioErrorKind::Unsupported(reason)))?;
    // Decoding and resampling overlap: the decoder runs on its own thread(s)
    // and hands over mono chunks. An MP3 decodes as two halves at once; the
    // second half waits in memory until the first has gone through.
    let (send, receive) = std::sync::mpsc::sync_channel::<Vec<f32>>(256);
    let halves = decoder.split()?;
    let declared_channels = decoder.channels();
    let channels = std::thread::scope(|scope| -> Result<usize, AudioError> {
        let mut tail = None;
        let head = match halves {
            Some((first, second)) => {
                tail = Some(scope.spawn(move || {
                    let mut samples = Vec::new();
                    second.decode(|chunk| samples.extend_from_slice(chunk));
                    samples
                }));
                scope.spawn(move || {
                    first.decode(|chunk| {
                        let _ = send.send(chunk.to_vec());
                    });
                    Ok(declared_channels)
                })
            }
            None => scope.spawn(move || -> Result<usize, AudioError> {
                while let Some(chunk) = decoder.next_chunk()? {
                    if send.send(chunk.to_vec()).is_err() {
                        break;
                    }
                }
                Ok(decoder.channels())
            }),
        };
        for chunk in receive {
            resampler.push(&chunk);
            progress(resampler.output());
        }
        let channels = head
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))?;
        if let Some(tail) = tail {
            let samples = tail
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            // No progress calls here: the decoders are done, so whatever
            // follows can use both cores on the rest at once.
            for chunk in samples.chunks(1 << 16) {
                resampler.push(chunk);
            }
        }
        Ok(channels)
    })?;
    let samples = resampler.finish();
    if samples.is_empty() {
        return Err(AudioError::new(path, AudioErrorKind::NoSamples));
    }
    Ok(Audio {
        samples,
        source_rate,
        source_channels: channels,
    })
}
