//! One call for all features of a song, and the model's input vectors.

use std::path::{Path, PathBuf};

use super::chroma::{N_CHROMA, PITCH_CLASSES, chroma_tuned};
use super::cqt::BINS_PER_OCTAVE;
use super::mfcc::{N_MFCC, mfcc};
use super::tempogram::{WIN, tempogram};
use super::tuning::TuningStream;
use super::{Matrix, beat, delta, frame_count, mel, onset, temporal};
use crate::audio::{Audio, AudioError, SAMPLE_RATE};

/// The shortest song we analyse, in seconds: below this there is no beat to
/// dance to (and the 9-frame delta filter would not fit).
pub const MIN_SECONDS: f64 = 1.0;

/// Why a song could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum FeatureError {
    /// The song is shorter than [`MIN_SECONDS`].
    #[error("the song is too short ({seconds:.2} s); at least {MIN_SECONDS} s is needed")]
    TooShort {
        /// The song's length.
        seconds: f64,
    },
    /// The samples hold NaN or infinite values.
    #[error("the audio holds non-finite samples")]
    NonFinite,
}

/// Which acoustic columns to use as the model's input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Width {
    /// The paper's 16 dimensions of Table 1; see [`Analysis::acoustic`].
    #[default]
    Paper,
    /// Everything: 20 MFCC, 20 deltas, 12 chroma, 384 tempogram lags and the
    /// onset strength (437 dimensions).
    Full,
}

/// Every feature of one song, frame-aligned at 25 frames per second.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The song's length in seconds.
    pub duration: f64,
    /// 20 MFCC per frame ([`mfcc`]).
    pub mfcc: Matrix,
    /// Their deltas ([`delta::delta`]).
    pub mfcc_delta: Matrix,
    /// 12 constant-Q chroma per frame, C first ([`super::chroma::chroma_cqt`]).
    pub chroma: Matrix,
    /// The tuning the chroma used, in fractions of a 1/36-octave bin.
    pub tuning: f64,
    /// Onset strength per frame ([`onset::onset_strength`]).
    pub onset: Vec<f32>,
    /// 384 tempogram lags per frame ([`tempogram`]).
    pub tempogram: Matrix,
    /// The tempo in BPM ([`beat::tempo`]); 0 for a song with no onsets at all.
    pub tempo: f64,
    /// Beat frames ([`beat::beat_track`]).
    pub beats: Vec<usize>,
    /// The three temporal indexes ([`temporal::temporal_indexes`]).
    pub temporal: Matrix,
}

/// Analyses a song at 22,050 Hz: MFCC, deltas, chroma, onset strength,
/// tempogram, tempo, beats and temporal indexes, all as librosa 0.11 computes
/// them with its defaults at hop 882.
pub fn analyze(audio: &Audio) -> Result<Analysis, FeatureError> {
    Analyzer::new().finish(&audio.samples)
}

/// A song file that could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum SongError {
    /// It could not be decoded.
    #[error(transparent)]
    Audio(#[from] AudioError),
    /// It decoded, but cannot be analysed (too short, say).
    #[error("{}: {source}", path.display())]
    Features {
        /// The song's path.
        path: PathBuf,
        /// What is wrong with it.
        source: FeatureError,
    },
}

/// Decodes and analyses a song file, starting the analysis while the song is
/// still being decoded (the same result as [`crate::audio::load`] then
/// [`analyze`], sooner).
pub fn analyze_file(path: &Path) -> Result<(Audio, Analysis), SongError> {
    let mut analyzer = Analyzer::new();
    let audio = crate::audio::load_with(path, |so_far| analyzer.advance(so_far))?;
    let analysis = analyzer
        .finish(&audio.samples)
        .map_err(|source| SongError::Features {
            path: path.to_path_buf(),
            source,
        })?;
    Ok((audio, analysis))
}

/// An analysis that runs while the song arrives: the frame-by-frame parts
/// (the mel spectrogram, the tuning estimate's spectral peaks) advance with
/// every call to [`Analyzer::advance`]; [`Analyzer::finish`] does the rest.
pub struct Analyzer {
    mel: mel::MelStream,
    tuning: TuningStream,
}

impl Default for Analyzer {
    fn default() -> Self {
        Self::new()
    }
}

impl Analyzer {
    /// An analysis with nothing heard yet.
    pub fn new() -> Self {
        Self {
            mel: mel::MelStream::new(),
            tuning: TuningStream::new(f64::from(SAMPLE_RATE)),
        }
    }

    /// Analyses the frames that `samples`, the song so far at 22,050 Hz,
    /// now completes.
    pub fn advance(&mut self, samples: &[f32]) {
        self.mel.advance(samples);
        self.tuning.advance(samples);
    }

    /// The analysis of the whole song, `samples` at 22,050 Hz.
    pub fn finish(self, samples: &[f32]) -> Result<Analysis, FeatureError> {
        let duration = samples.len() as f64 / f64::from(SAMPLE_RATE);
        if duration < MIN_SECONDS {
            return Err(FeatureError::TooShort { seconds: duration });
        }
        if samples.iter().any(|v| !v.is_finite()) {
            return Err(FeatureError::NonFinite);
        }
        let Self { mel, tuning } = self;
        let tuning = tuning.finish(samples, BINS_PER_OCTAVE);
        let ((mfcc, mfcc_delta, onset, tempogram, tempo, beats), chroma) = rayon::join(
            || {
                let mut mel_db = mel.finish(samples);
                mel::power_to_db(&mut mel_db);
                let mfcc = mfcc(&mel_db, N_MFCC);
                let onset = onset::onset_strength(&mel_db);
                drop(mel_db);
                let mfcc_delta = delta::delta(&mfcc);
                let tempogram = tempogram(&onset, WIN);
                let silent = onset.iter().all(|&v| v == 0.0);
                let tempo = if silent { 0.0 } else { beat::tempo(&onset) };
                let beats = beat::beat_track(&onset, tempo);
                (mfcc, mfcc_delta, onset, tempogram, tempo, beats)
            },
            || chroma_tuned(samples, tuning),
        );
        let temporal = temporal::temporal_indexes(frame_count(samples.len()), &beats, tempo);
        Ok(Analysis {
            duration,
            mfcc,
            mfcc_delta,
            chroma,
            tuning,
            onset,
            tempogram,
            tempo,
            beats,
            temporal,
        })
    }
}

impl Analysis {
    /// The number of frames.
    pub fn frames(&self) -> usize {
        self.onset.len()
    }

    /// The beat period in frames at the song's tempo (120 BPM if it has none).
    pub fn beat_period(&self) -> f64 {
        beat::period_at(self.tempo)
    }

    /// The acoustic input vectors, frames x dimensions, with a name per
    /// column.
    ///
    /// [`Width::Paper`] gives the 16 dimensions of the paper's Table 1. The
    /// paper does not say which coefficients it kept, so:
    /// - MFCC 1-3 and their deltas: the spectral envelope's broad shape;
    ///   MFCC 0 is left out because it is overall loudness, which depends on
    ///   the recording level rather than the music (and onset strength
    ///   already carries the dynamics).
    /// - The 4 strongest pitch classes of the song (by mean chroma),
    ///   strongest first: fixed classes such as C, D, E, F would mean
    ///   different things in every key, while "the song's main pitch
    ///   classes" carries the harmony whatever the key.
    /// - The tempogram at lags of 1/2, 1, 2, 3 and 4 beats of the song's
    ///   tempo: how strongly the music repeats after a half beat, a beat, and
    ///   after bars of 2, 3 and 4 beats, which tells 3/4 (waltz) from 4/4
    ///   (rumba, cha-cha, tango) whatever the tempo.
    /// - The onset strength.
    pub fn acoustic(&self, width: Width) -> (Matrix, Vec<String>) {
        let mut cols: Vec<(String, Vec<f32>)> = Vec::new();
        match width {
            Width::Paper => {
                for k in 1..=3 {
                    cols.push((format!("mfcc{k}"), self.mfcc.column(k)));
                }
                for k in 1..=3 {
                    cols.push((format!("mfcc_delta{k}"), self.mfcc_delta.column(k)));
                }
                for (rank, class) in self
                    .strongest_pitch_classes()
                    .into_iter()
                    .take(4)
                    .enumerate()
                {
                    cols.push((format!("chroma_top{}", rank + 1), self.chroma.column(class)));
                }
                for (name, beats) in [("0.5", 0.5), ("1", 1.0), ("2", 2.0), ("3", 3.0), ("4", 4.0)]
                {
                    let lag = (beats * self.beat_period())
                        .round()
                        .clamp(1.0, (WIN - 1) as f64);
                    cols.push((
                        format!("tempogram_{name}beat"),
                        self.tempogram.column(lag as usize),
                    ));
                }
            }
            Width::Full => {
                for k in 0..N_MFCC {
                    cols.push((format!("mfcc{k}"), self.mfcc.column(k)));
                }
                for k in 0..N_MFCC {
                    cols.push((format!("mfcc_delta{k}"), self.mfcc_delta.column(k)));
                }
                for (c, name) in PITCH_CLASSES.iter().enumerate() {
                    cols.push((format!("chroma_{name}"), self.chroma.column(c)));
                }
                for lag in 0..WIN {
                    cols.push((format!("tempogram_lag{lag}"), self.tempogram.column(lag)));
                }
            }
        }
        cols.push(("onset_strength".into(), self.onset.clone()));
        let frames = self.frames();
        let dims = cols.len();
        let mut m = Matrix::zeros(frames, dims);
        for (c, (_, values)) in cols.iter().enumerate() {
            for (t, &v) in values.iter().enumerate() {
                m.row_mut(t)[c] = v;
            }
        }
        (m, cols.into_iter().map(|(name, _)| name).collect())
    }

    /// The acoustic vectors of [`Self::acoustic`] followed by the three
    /// temporal indexes: the table `dance2gltf features` writes.
    pub fn table(&self, width: Width) -> (Matrix, Vec<String>) {
        let (acoustic, mut names) = self.acoustic(width);
        names.extend(temporal::NAMES.iter().map(|s| s.to_string()));
        let dims = names.len();
        let mut m = Matrix::zeros(self.frames(), dims);
        for t in 0..self.frames() {
            let row = m.row_mut(t);
            row[..acoustic.cols()].copy_from_slice(acoustic.row(t));
            row[acoustic.cols()..].copy_from_slice(self.temporal.row(t));
        }
        (m, names)
    }

    /// Pitch classes ordered by their mean chroma over the song, strongest
    /// first (ties keep the lower class first).
    pub fn strongest_pitch_classes(&self) -> Vec<usize> {
        let means: Vec<f64> = (0..N_CHROMA)
            .map(|c| {
                self.chroma
                    .column(c)
                    .iter()
                    .map(|&v| f64::from(v))
                    .sum::<f64>()
            })
            .collect();
        let mut order: Vec<usize> = (0..N_CHROMA).collect();
        order.sort_by(|&a, &b| means[b].total_cmp(&means[a]));
        order
    }
}
