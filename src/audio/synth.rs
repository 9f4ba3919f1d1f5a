//! A synthesised dance tune with a known tempo, for demos and tests.
//!
//! Four-bar chord loop (C, A minor, F, G) with a kick drum on every beat, a
//! hi-hat on the off-beats, a bass on the root and an arpeggio in eighth
//! notes; the first beat of each bar is accented, so the metre is audible.
//! Everything is deterministic: the same settings give the same samples.

use std::path::Path;

use crate::output::{OutputError, write_atomically};

/// Settings of [`synthesize`].
#[derive(Debug, Clone, Copy)]
pub struct Tune {
    /// Tempo in beats per minute.
    pub bpm: f64,
    /// Beats per bar (3 for a waltz, 4 otherwise).
    pub beats_per_bar: usize,
    /// Length in seconds.
    pub seconds: f64,
    /// Sample rate in Hz.
    pub sample_rate: u32,
}

impl Default for Tune {
    /// 125 BPM in 4/4 for 30 s at 44.1 kHz.
    fn default() -> Self {
        Self {
            bpm: 125.0,
            beats_per_bar: 4,
            seconds: 30.0,
            sample_rate: 44_100,
        }
    }
}

/// MIDI notes of the chord loop, one chord a bar: C, Am, F, G.
const CHORDS: [[u8; 3]; 4] = [[60, 64, 67], [57, 60, 64], [53, 57, 60], [55, 59, 62]];

fn midi_hz(note: f64) -> f64 {
    440.0 * 2f64.powf((note - 69.0) / 12.0)
}

/// The tune as mono samples in [-1, 1].
pub fn synthesize(tune: &Tune) -> Vec<f32> {
    let sr = f64::from(tune.sample_rate);
    let n = (tune.seconds * sr).round() as usize;
    let beat = 60.0 / tune.bpm;
    let bar = beat * tune.beats_per_bar as f64;
    let mut noise_state: u32 = 0x1234_5678;
    let tau = std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let t = i as f64 / sr;
            let beat_index = (t / beat).floor();
            let in_beat = t - beat_index * beat;
            let accent = if (beat_index as usize).is_multiple_of(tune.beats_per_bar) {
                1.0
            } else {
                0.6
            };
            let chord = CHORDS[((t / bar).floor() as usize) % CHORDS.len()];
            // Kick: a falling sine, 150 -> 50 Hz, on every beat.
            let kick_freq = 50.0 + 100.0 * (-in_beat * 30.0).exp();
            let kick = accent * (-in_beat * 12.0).exp() * (tau * kick_freq * in_beat).sin();
            // Hi-hat: a noise burst half a beat after each kick.
            noise_state ^= noise_state << 13;
            noise_state ^= noise_state >> 17;
            noise_state ^= noise_state << 5;
            let noise = f64::from(noise_state) / f64::from(u32::MAX) * 2.0 - 1.0;
            let off = t - (beat_index + 0.5) * beat;
            let hat = if off >= 0.0 {
                0.25 * (-off * 60.0).exp() * noise
            } else {
                0.0
            };
            // Bass on the chord's root, two octaves down, plucked on each beat.
            let bass = 0.35
                * (-in_beat * 4.0).exp()
                * (tau * midi_hz(f64::from(chord[0]) - 24.0) * t).sin();
            // Arpeggio in eighth notes over the chord, an octave up.
            let eighth = (t / (beat / 2.0)).floor() as usize;
            let in_eighth = t - eighth as f64 * beat / 2.0;
            let note = f64::from(chord[eighth % 3]) + 12.0;
            let arp = 0.15 * (-in_eighth * 8.0).exp() * (tau * midi_hz(note) * t).sin();
            // Soft sustained pad of the whole chord.
            let pad: f64 = chord
                .iter()
                .map(|&m| (tau * midi_hz(f64::from(m)) * t).sin())
                .sum::<f64>()
                * 0.04;
            (0.45 * kick + hat + bass + arp + pad).clamp(-1.0, 1.0) as f32
        })
        .collect()
}

/// Writes `samples` as a 16-bit PCM WAV file with `channels` identical
/// channels.
pub fn write_wav(
    path: &Path,
    samples: &[f32],
    sample_rate: u32,
    channels: u16,
) -> Result<(), OutputError> {
    let spec = hound::WavSpec {
        channels,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut bytes = std::io::Cursor::new(Vec::new());
    {
        let mut wav = hound::WavWriter::new(&mut bytes, spec).map_err(|e| wav_error(path, e))?;
        for &s in samples {
            let v = (s.clamp(-1.0, 1.0) * 32767.0).round() as i16;
            for _ in 0..channels {
                wav.write_sample(v).map_err(|e| wav_error(path, e))?;
            }
        }
        wav.finalize().map_err(|e| wav_error(path, e))?;
    }
    write_atomically(path, &bytes.into_inner())
}

fn wav_error(path: &Path, e: hound::Error) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    }
}
