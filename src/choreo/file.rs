//! The unit library file.
//!
//! Layout: the 8 bytes `D2GUNITS`, the header length as a little-endian
//! `u32`, the header as JSON ([`Header`]: format version, the model's
//! fingerprint, the sources, and per unit its style, source, bar, frame
//! count and beats), then the body compressed with deflate. The body holds,
//! unit after unit:
//!
//! - the frames, quantised to `i16` with the steps of [`quantum`] (0.05 cm
//!   for positions, 0.01 cm a frame for the steps, 10⁻⁴ rad a frame for the
//!   turn), each channel stored as its first value and then the differences
//!   from frame to frame (a smooth motion's small differences compress
//!   well);
//! - one byte per frame for the feet (bit 0 the left planted, bit 1 the
//!   right);
//! - the music and the code of each beat as half-precision floats.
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

/// The format version this code reads and writes.
pub const VERSION: u32 = 1;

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
        let mut body = Vec::new();
        for unit in &self.units {
            encode_unit(unit, self.code_dims, &mut body)?;
        }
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
                "format version {}, this build reads {VERSION}",
                header.version
            )));
        }
        let mut body = Vec::new();
        DeflateDecoder::new(&rest[len..])
            .read_to_end(&mut body)
            .map_err(|e| format(&format!("body: {e}")))?;
        let mut reader = Reader {
            bytes: &body,
            at: 0,
        };
        let mut units = Vec::with_capacity(header.units.len());
        for u in header.units {
            if u.source >= header.sources.len() {
                return Err(format(&format!("unit of unknown source {}", u.source)));
            }
            let per_bar = u.beats.len().checked_sub(1).filter(|&p| p > 0);
            let per_bar = per_bar.ok_or_else(|| format("a unit without beats"))?;
            units.push(decode_unit(u, per_bar, header.code_dims, &mut reader)?);
        }
        if reader.at != body.len() {
            return Err(format("the body is longer than its units"));
        }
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

fn encode_unit(unit: &Unit, code_dims: usize, out: &mut Vec<u8>) -> Result<(), LibraryError> {
    for c in 0..DIMS {
        let q = quantum(c);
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
            out.extend_from_slice(&delta.to_le_bytes());
            previous = value;
        }
    }
    out.extend(
        unit.feet
            .iter()
            .map(|f| u8::from(f[0]) | (u8::from(f[1]) << 1)),
    );
    let per_bar = unit.beats_per_bar();
    if unit.music.len() != per_bar * ACOUSTIC_DIMS || unit.code.len() != per_bar * code_dims {
        return Err(LibraryError::Format(
            "a unit's music or code does not match its beats".into(),
        ));
    }
    for &v in unit.music.iter().chain(&unit.code) {
        out.extend_from_slice(&f16::from_f32(v).to_le_bytes());
    }
    Ok(())
}

/// Reads values off the decompressed body.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], LibraryError> {
        let slice = self
            .bytes
            .get(self.at..self.at + n)
            .ok_or_else(|| LibraryError::Format("the body ends inside a unit".into()))?;
        self.at += n;
        Ok(slice)
    }
}

fn decode_unit(
    u: UnitHeader,
    per_bar: usize,
    code_dims: usize,
    reader: &mut Reader<'_>,
) -> Result<Unit, LibraryError> {
    let n = u.frames;
    let mut frames: Vec<Target> = vec![[0.0; DIMS]; n];
    for c in 0..DIMS {
        let q = quantum(c);
        let raw = reader.take(2 * n)?;
        let mut value = 0i32;
        for (frame, pair) in frames.iter_mut().zip(raw.chunks_exact(2)) {
            value += i32::from(i16::from_le_bytes([pair[0], pair[1]]));
            frame[c] = value as f32 * q;
        }
    }
    let feet = reader
        .take(n)?
        .iter()
        .map(|&b| [b & 1 != 0, b & 2 != 0])
        .collect();
    let halves = |reader: &mut Reader<'_>, count: usize| -> Result<Vec<f32>, LibraryError> {
        Ok(reader
            .take(2 * count)?
            .chunks_exact(2)
            .map(|p| f16::from_le_bytes([p[0], p[1]]).to_f32())
            .collect())
    };
    let music = halves(reader, per_bar * ACOUSTIC_DIMS)?;
    let code = halves(reader, per_bar * code_dims)?;
    Ok(Unit {
        style: u.style,
        source: u.source,
        bar: u.bar,
        frames,
        beats: u.beats,
        feet,
        music,
        code,
    })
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
                .position(|w| w == b"\"version\":1")
                .unwrap();
        wrong[at + 10] = b'7';
        assert!(err(&wrong).contains("format version 7"));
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
