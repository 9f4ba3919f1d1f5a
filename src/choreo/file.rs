//! The unit library file.
//!
//! Layout: the 8 bytes `D2GUNITS`, the header length as a little-endian
//! `u32`, the header as JSON ([`Header`]: format version, the model's
//! fingerprint, the sources, and per unit its style, source, bar, frame
//! count and beats), then the body compressed with deflate. The body holds,
//! in this order:
//!
//! - the frames of all units, quantised to `i16` with the steps of
//!   [`quantum`] (0.05 cm for positions, 0.01 cm a frame for the steps,
//!   10⁻⁴ rad a frame for the turn). Channel by channel, and within a
//!   channel unit after unit, each value is stored as its difference from
//!   the frame before (the first frame of a unit from zero), zigzag-coded
//!   so that small steps either way are small numbers; the low bytes of all
//!   of them come first, then the high bytes. A smooth motion's steps are
//!   small, so the high bytes are nearly all zero and one channel's steps
//!   look alike from unit to unit, which deflate packs far tighter than
//!   the same numbers unit by unit with their bytes side by side (format
//!   version 1; docs/choreography.md has both sizes);
//! - one byte per frame for the feet (bit 0 the left planted, bit 1 the
//!   right), unit after unit;
//! - per unit, the music and the code of each beat as half-precision
//!   floats.
//!
//! All integers are little-endian.

use std::io::{Read, Write};
use std::path::Path;

use flate2::Compression;
use flate2::read::DeflateDecoder;
use flate2::write::DeflateEncoder;
use half::f16;
use serde::{Deserialize, Serialize};

use crate::model::config::ACOUSTIC_DIMS;
use crate::motion::Style;
use crate::motion::target::{DIMS, POSE_DIMS, Target};

use super::library::{Library, LibraryError, Source};
use super::unit::Unit;

/// First bytes of every unit library file.
pub const MAGIC: &[u8; 8] = b"D2GUNITS";

/// The format version this code reads and writes (version 1 stored the
/// body unit by unit).
pub const VERSION: u32 = 2;

/// The quantisation step of each target channel: 0.05 cm for the 63 pose
/// features and the height, 0.01 cm a frame for the forward and sideways
/// steps, 10⁻⁴ rad a frame for the turn. Each is under a tenth of what
/// the capture's markers jitter by.
pub fn quantum(channel: usize) -> f32 {
    match channel {
        c if c < POSE_DIMS => 0.05,
        c if c == POSE_DIMS || c == POSE_DIMS + 1 => 0.01,
        c if c == POSE_DIMS + 2 => 0.05,
        _ => 1e-4,
    }
}

/// The JSON header of a unit library file.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Header {
    version: u32,
    model: u32,
    code_dims: usize,
    sources: Vec<Source>,
    units: Vec<UnitHeader>,
}

/// What the header says of one unit; its arrays are in the body.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct UnitHeader {
    style: Style,
    source: usize,
    bar: usize,
    frames: usize,
    beats: Vec<f32>,
}

impl UnitHeader {
    /// Beats a bar: one fewer than the beats listed (the last is the next
    /// bar's downbeat).
    fn beats_per_bar(&self) -> usize {
        self.beats.len().saturating_sub(1)
    }

    /// The half floats of music and code this unit has in the body.
    fn halves(&self, code_dims: usize) -> Option<usize> {
        self.beats_per_bar()
            .checked_mul(ACOUSTIC_DIMS.checked_add(code_dims)?)
    }
}

impl Library {
    /// The library as file bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, LibraryError> {
        let header = Header {
            version: VERSION,
            model: self.model,
            code_dims: self.code_dims,
            sources: self.sources.clone(),
            units: self
                .units
                .iter()
                .map(|u| UnitHeader {
                    style: u.style,
                    source: u.source,
                    bar: u.bar,
                    frames: u.frames.len(),
                    beats: u.beats.clone(),
                })
                .collect(),
        };
        let json = serde_json::to_vec(&header).map_err(|e| LibraryError::Format(e.to_string()))?;
        let body = encode_body(&self.units, self.code_dims)?;
        let mut out = Vec::with_capacity(json.len() + body.len() / 2);
        out.extend_from_slice(MAGIC);
        let len = u32::try_from(json.len())
            .map_err(|_| LibraryError::Format("header too long".into()))?;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&json);
        let mut encoder = DeflateEncoder::new(out, Compression::best());
        encoder
            .write_all(&body)
            .map_err(|e| LibraryError::Format(e.to_string()))?;
        encoder
            .finish()
            .map_err(|e| LibraryError::Format(e.to_string()))
    }

    /// Reads a library from file bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Library, LibraryError> {
        let format = |m: &str| LibraryError::Format(m.to_string());
        let rest = bytes
            .strip_prefix(MAGIC.as_slice())
            .ok_or_else(|| format("it does not start with D2GUNITS"))?;
        let (len, rest) = rest
            .split_first_chunk::<4>()
            .ok_or_else(|| format("it ends before the header"))?;
        let len = u32::from_le_bytes(*len) as usize;
        let json = rest
            .get(..len)
            .ok_or_else(|| format("it ends inside the header"))?;
        let header: Header =
            serde_json::from_slice(json).map_err(|e| format(&format!("header: {e}")))?;
        if header.version != VERSION {
            return Err(format(&format!(
                "format version {}, this build reads {VERSION} \
                 (rebuild it with `dance2gltf build-library`)",
                header.version
            )));
        }
        for u in &header.units {
            if u.source >= header.sources.len() {
                return Err(format(&format!("unit of unknown source {}", u.source)));
            }
            if u.beats_per_bar() == 0 {
                return Err(format("a unit without beats"));
            }
        }
        let expected = body_len(&header.units, header.code_dims)
            .ok_or_else(|| format("the header's units are too long"))?;
        let body = inflate(&rest[len..], expected)?;
        let units = decode_body(header.units, header.code_dims, &body);
        Ok(Library {
            model: header.model,
            code_dims: header.code_dims,
            sources: header.sources,
            units,
        })
    }

    /// Writes the library to a file.
    pub fn save(&self, path: &Path) -> Result<(), LibraryError> {
        let bytes = self.to_bytes()?;
        crate::output::write_atomically(path, &bytes).map_err(|e| LibraryError::Io {
            path: path.display().to_string(),
            source: e.source,
        })
    }

    /// Reads a library file; its errors name the file.
    pub fn load(path: &Path) -> Result<Library, LibraryError> {
        let bytes = std::fs::read(path).map_err(|source| LibraryError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Library::from_bytes(&bytes).map_err(|reason| LibraryError::File {
            path: path.display().to_string(),
            reason: Box::new(reason),
        })
    }
}

/// A difference from frame to frame as an unsigned number that is small
/// when the difference is small either way: 0, -1, 1, -2, 2... as 0, 1,
/// 2, 3, 4...
fn zigzag(delta: i16) -> u16 {
    ((delta << 1) ^ (delta >> 15)) as u16
}

/// The difference [`zigzag`] coded.
fn unzigzag(step: u16) -> i16 {
    ((step >> 1) as i16) ^ -((step & 1) as i16)
}

/// The body's bytes for a header's units, or `None` if they would not fit
/// in memory's addresses.
fn body_len(units: &[UnitHeader], code_dims: usize) -> Option<usize> {
    units.iter().try_fold(0usize, |sum, u| {
        let frames = u.frames.checked_mul(2 * DIMS + 1)?;
        let halves = u.halves(code_dims)?.checked_mul(2)?;
        sum.checked_add(frames)?.checked_add(halves)
    })
}

/// The body, decompressed, refused unless it is the `expected` length its
/// header's units add up to; no more than that is taken from the stream.
fn inflate(stream: &[u8], expected: usize) -> Result<Vec<u8>, LibraryError> {
    let format = |m: String| LibraryError::Format(m);
    let mut body = Vec::new();
    DeflateDecoder::new(stream)
        .take(expected as u64 + 1)
        .read_to_end(&mut body)
        .map_err(|e| format(format!("body: {e}")))?;
    match body.len().cmp(&expected) {
        std::cmp::Ordering::Less => Err(format("the body ends inside a unit".into())),
        std::cmp::Ordering::Greater => Err(format("the body is longer than its units".into())),
        std::cmp::Ordering::Equal => Ok(body),
    }
}

/// The body of `units` (see the module's documentation).
fn encode_body(units: &[Unit], code_dims: usize) -> Result<Vec<u8>, LibraryError> {
    for unit in units {
        let per_bar = unit.beats_per_bar();
        if unit.music.len() != per_bar * ACOUSTIC_DIMS || unit.code.len() != per_bar * code_dims {
            return Err(LibraryError::Format(
                "a unit's music or code does not match its beats".into(),
            ));
        }
    }
    let frames: usize = units.iter().map(|u| u.frames.len()).sum();
    let mut steps = Vec::with_capacity(frames * DIMS);
    for c in 0..DIMS {
        let q = quantum(c);
        for unit in units {
            let mut previous = 0i32;
            for frame in &unit.frames {
                let value = (frame[c] / q).round();
                if !value.is_finite() || value.abs() > f32::from(i16::MAX) {
                    return Err(LibraryError::Format(format!(
                        "channel {c} value {} is out of the format's range",
                        frame[c]
                    )));
                }
                let value = value as i32;
                let delta = i16::try_from(value - previous).map_err(|_| {
                    LibraryError::Format(format!("channel {c} jumps too far between frames"))
                })?;
                steps.push(zigzag(delta));
                previous = value;
            }
        }
    }
    let mut out = Vec::with_capacity(steps.len() * 2 + frames);
    out.extend(steps.iter().map(|s| s.to_le_bytes()[0]));
    out.extend(steps.iter().map(|s| s.to_le_bytes()[1]));
    for unit in units {
        out.extend(
            unit.feet
                .iter()
                .map(|f| u8::from(f[0]) | (u8::from(f[1]) << 1)),
        );
    }
    for unit in units {
        for &v in unit.music.iter().chain(&unit.code) {
            out.extend_from_slice(&f16::from_f32(v).to_le_bytes());
        }
    }
    Ok(out)
}

/// The units of a body whose length [`body_len`] has checked.
fn decode_body(headers: Vec<UnitHeader>, code_dims: usize, body: &[u8]) -> Vec<Unit> {
    let total: usize = headers.iter().map(|u| u.frames).sum();
    let (low, rest) = body.split_at(total * DIMS);
    let (high, rest) = rest.split_at(total * DIMS);
    let (feet, mut halves) = rest.split_at(total);
    // Unit by unit, so that the frames written stay in the cache; a unit's
    // steps in one channel are a run of each plane.
    let mut first = 0;
    let frames: Vec<Vec<Target>> = headers
        .iter()
        .map(|u| {
            let mut frames = vec![[0.0; DIMS]; u.frames];
            for c in 0..DIMS {
                let q = quantum(c);
                let run = c * total + first..c * total + first + u.frames;
                let steps = low[run.clone()].iter().zip(&high[run]);
                let mut value = 0i32;
                for (frame, (&lo, &hi)) in frames.iter_mut().zip(steps) {
                    value += i32::from(unzigzag(u16::from_le_bytes([lo, hi])));
                    frame[c] = value as f32 * q;
                }
            }
            first += u.frames;
            frames
        })
        .collect();
    let mut feet = feet.iter().map(|&b| [b & 1 != 0, b & 2 != 0]);
    let mut half_floats = |count: usize| -> Vec<f32> {
        let (these, after) = halves.split_at(2 * count);
        halves = after;
        these
            .chunks_exact(2)
            .map(|p| f16::from_le_bytes([p[0], p[1]]).to_f32())
            .collect()
    };
    headers
        .into_iter()
        .zip(frames)
        .map(|(u, frames)| {
            let per_bar = u.beats_per_bar();
            let feet = feet.by_ref().take(u.frames).collect();
            let music = half_floats(per_bar * ACOUSTIC_DIMS);
            let code = half_floats(per_bar * code_dims);
            Unit {
                style: u.style,
                source: u.source,
                bar: u.bar,
                frames,
                beats: u.beats,
                feet,
                music,
                code,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::timing::Circular;

    /// A small library of two units of made-up motion.
    pub(crate) fn tiny() -> Library {
        let unit = |bar: usize, phase: f32| Unit {
            style: Style::WALTZ,
            source: 0,
            bar,
            frames: (0..52)
                .map(|t| {
                    std::array::from_fn(|d| {
                        let x = t as f32 * 0.12 + d as f32 * 0.7 + phase;
                        if d < POSE_DIMS {
                            40.0 * x.sin()
                        } else {
                            0.3 * x.cos()
                        }
                    })
                })
                .collect(),
            beats: vec![0.2, 17.1, 34.3, 51.4],
            feet: (0..52).map(|t| [t % 3 == 0, t % 5 == 0]).collect(),
            music: (0..3 * ACOUSTIC_DIMS).map(|k| k as f32 / 10.0).collect(),
            code: (0..3 * 8).map(|k| -(k as f32) / 7.0).collect(),
        };
        Library {
            model: 0xdead_beef,
            code_dims: 8,
            sources: vec![Source {
                name: "DANCE_W_1".into(),
                style: Style::WALTZ,
                tempo: 88.2,
                beat_frames: 17.0,
                lock: Circular {
                    mean: 0.8,
                    r: 0.6,
                    n: 30,
                },
                downbeat_shift: 1,
                kept: true,
            }],
            units: vec![unit(0, 0.0), unit(1, 1.0)],
        }
    }

    #[test]
    fn a_library_comes_back_within_its_quanta() {
        let lib = tiny();
        let bytes = lib.to_bytes().unwrap();
        let back = Library::from_bytes(&bytes).unwrap();
        assert_eq!(back.model, lib.model);
        assert_eq!(back.sources, lib.sources);
        for (a, b) in lib.units.iter().zip(&back.units) {
            assert_eq!((a.style, a.source, a.bar), (b.style, b.source, b.bar));
            assert_eq!(a.beats, b.beats);
            assert_eq!(a.feet, b.feet);
            for (fa, fb) in a.frames.iter().zip(&b.frames) {
                for c in 0..DIMS {
                    assert!(
                        (fa[c] - fb[c]).abs() <= 0.5 * quantum(c) + 1e-4,
                        "channel {c}"
                    );
                }
            }
            for (x, y) in a
                .music
                .iter()
                .chain(&a.code)
                .zip(b.music.iter().chain(&b.code))
            {
                assert!((x - y).abs() <= 2e-3 * x.abs().max(1.0));
            }
        }
    }

    #[test]
    fn damaged_files_are_refused_with_a_reason() {
        let bytes = tiny().to_bytes().unwrap();
        let err = |b: &[u8]| Library::from_bytes(b).unwrap_err().to_string();
        assert!(err(b"D2GMODEL....").contains("does not start with D2GUNITS"));
        assert!(err(&bytes[..10]).contains("ends"));
        assert!(err(&bytes[..bytes.len() - 40]).contains("body"));
        let mut wrong = bytes.clone();
        let at = 12
            + wrong[12..]
                .windows(11)
                .position(|w| w == b"\"version\":2")
                .unwrap();
        wrong[at + 10] = b'7';
        assert!(err(&wrong).contains("format version 7"));
    }

    #[test]
    fn a_body_must_be_as_long_as_its_units() {
        let bytes = tiny().to_bytes().unwrap();
        let err = |b: &[u8]| Library::from_bytes(b).unwrap_err().to_string();
        let header = 12 + u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
        // The header's first unit claims a frame more, or one fewer, than
        // the body holds.
        let with_frames = |change: i64| {
            let mut json: serde_json::Value = serde_json::from_slice(&bytes[12..header]).unwrap();
            let frames = &mut json["units"][0]["frames"];
            *frames = (frames.as_i64().unwrap() + change).into();
            let json = serde_json::to_vec(&json).unwrap();
            let mut out = MAGIC.to_vec();
            out.extend_from_slice(&(json.len() as u32).to_le_bytes());
            out.extend_from_slice(&json);
            out.extend_from_slice(&bytes[header..]);
            out
        };
        assert!(err(&with_frames(1)).contains("ends inside a unit"));
        assert!(err(&with_frames(-1)).contains("longer than its units"));
        // A claim of more frames than memory has addresses for.
        assert!(err(&with_frames(i64::MAX / 2)).contains("too long"));
    }

    #[test]
    fn a_damaged_file_s_error_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("units.d2u");
        std::fs::write(&path, b"D2GUNITS").unwrap();
        let err = Library::load(&path).unwrap_err().to_string();
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains("ends"), "{err}");
        let missing = dir.path().join("missing.d2u");
        let err = Library::load(&missing).unwrap_err().to_string();
        assert!(err.contains("missing.d2u"), "{err}");
    }
}
