//! Decoding any file symphonia reads into a stream of mono chunks.

use std::fs::File;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use symphonia::core::audio::AudioBufferRef;
use symphonia::core::audio::SampleBuffer;
use symphonia::core::codecs::{
    CODEC_TYPE_MP3, CODEC_TYPE_NULL, CodecParameters, Decoder, DecoderOptions,
};
use symphonia::core::errors::Error as SymphoniaError;
use symphonia::core::formats::{FormatOptions, FormatReader, Packet};
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;
use symphonia::core::probe::Hint;

use super::error::{AudioError, AudioErrorKind};

/// The highest sample rate we accept, in Hz; anything above is a damaged header.
const MAX_SAMPLE_RATE: u32 = 768_000;

/// Decodes a song packet by packet, averaging its channels into one.
///
/// A damaged packet in the middle of a stream is skipped, as players do; a
/// stream that ends early (a truncated file) simply ends.
pub struct MonoDecoder {
    path: PathBuf,
    format: Box<dyn FormatReader>,
    decoder: Box<dyn Decoder>,
    track_id: u32,
    sample_rate: u32,
    channels: usize,
    params: CodecParameters,
    mixer: Mixer,
    decoded_frames: u64,
    last_error: Option<String>,
}

impl MonoDecoder {
    /// Opens `path` and finds its first audio track. MP3 is read gaplessly.
    pub fn open(path: &Path) -> Result<Self, AudioError> {
        let err = |kind| AudioError::new(path, kind);
        let file = File::open(path).map_err(|e| match e.kind() {
            ErrorKind::NotFound => err(AudioErrorKind::NotFound),
            _ => err(AudioErrorKind::Io(e)),
        })?;
        if file.metadata().map(|m| m.is_dir()).unwrap_or(false) {
            return Err(err(AudioErrorKind::Unsupported("it is a directory".into())));
        }
        let stream = MediaSourceStream::new(Box::new(file), Default::default());
        let mut hint = Hint::new();
        if let Some(ext) = path.extension().and_then(|e| e.to_str()) {
            hint.with_extension(ext);
        }
        let format_options = FormatOptions {
            enable_gapless: true,
            ..Default::default()
        };
        let probed = symphonia::default::get_probe()
            .format(&hint, stream, &format_options, &MetadataOptions::default())
            .map_err(|e| match e {
                SymphoniaError::IoError(io) if io.kind() != ErrorKind::UnexpectedEof => {
                    err(AudioErrorKind::Io(io))
                }
                _ => err(AudioErrorKind::Unsupported(
                    "not a recognised audio format".into(),
                )),
            })?;
        let format = probed.format;
        let track = format
            .tracks()
            .iter()
            .find(|t| t.codec_params.codec != CODEC_TYPE_NULL)
            .ok_or_else(|| err(AudioErrorKind::Unsupported("no audio track".into())))?;
        let params = track.codec_params.clone();
        let track_id = track.id;
        let sample_rate = params
            .sample_rate
            .filter(|&r| r > 0 && r <= MAX_SAMPLE_RATE)
            .ok_or_else(|| {
                err(AudioErrorKind::Corrupt(
                    "missing or impossible sample rate".into(),
                ))
            })?;
        let decoder = symphonia::default::get_codecs()
            .make(&params, &DecoderOptions::default())
            .map_err(|e| err(AudioErrorKind::Unsupported(format!("codec: {e}"))))?;
        Ok(Self {
            path: path.to_path_buf(),
            track_id,
            channels: params.channels.map(|c| c.count()).unwrap_or(0),
            format,
            decoder,
            sample_rate,
            params,
            mixer: Mixer::default(),
            decoded_frames: 0,
            last_error: None,
        })
    }

    /// The file's sample rate in Hz.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// The file's channel count as its header declares it (0 if it does not).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The next decoded chunk, averaged to mono, or `None` at the end.
    pub fn next_chunk(&mut self) -> Result<Option<&[f32]>, AudioError> {
        loop {
            let packet = match self.format.next_packet() {
                Ok(packet) => packet,
                Err(SymphoniaError::IoError(e)) if e.kind() == ErrorKind::UnexpectedEof => {
                    return self.end();
                }
                Err(SymphoniaError::ResetRequired) => return self.end(),
                Err(e) => {
                    // A damaged container after some good audio: keep what we have.
                    self.last_error = Some(e.to_string());
                    return self.end();
                }
            };
            if packet.track_id() != self.track_id {
                continue;
            }
            let decoded = match self.decoder.decode(&packet) {
                Ok(decoded) => decoded,
                Err(SymphoniaError::DecodeError(e)) => {
                    self.last_error = Some(e.to_string());
                    continue;
                }
                Err(SymphoniaError::IoError(e)) => {
                    self.last_error = Some(e.to_string());
                    continue;
                }
                Err(e) => {
                    return Err(AudioError::new(
                        &self.path,
                        AudioErrorKind::Corrupt(e.to_string()),
                    ));
                }
            };
            let channels = decoded.spec().channels.count();
            let frames = decoded.frames();
            if frames == 0 || channels == 0 {
                continue;
            }
            if self.channels == 0 {
                self.channels = channels;
            }
            self.decoded_frames += frames as u64;
            return Ok(Some(self.mixer.mix(decoded)));
        }
    }

    fn end(&mut self) -> Result<Option<&[f32]>, AudioError> {
        match (&self.last_error, self.decoded_frames) {
            (Some(why), 0) => Err(AudioError::new(
                &self.path,
                AudioErrorKind::Corrupt(format!("no frame could be decoded ({why})")),
            )),
            _ => Ok(None),
        }
    }
}

/// Averages decoded buffers of any layout into mono.
#[derive(Default)]
struct Mixer {
    interleaved: Option<SampleBuffer<f32>>,
    mono: Vec<f32>,
}

impl Mixer {
    /// The buffer's frames, each the mean of its channels.
    fn mix(&mut self, decoded: AudioBufferRef<'_>) -> &[f32] {
        let frames = decoded.frames();
        let channels = decoded.spec().channels.count();
        let needed = decoded.capacity() * channels;
        if self
            .interleaved
            .as_ref()
            .is_none_or(|b| b.capacity() < needed)
        {
            self.interleaved = Some(SampleBuffer::new(
                decoded.capacity() as u64,
                *decoded.spec(),
            ));
        }
        let interleaved = self.interleaved.as_mut().expect("buffer allocated above");
        interleaved.copy_interleaved_ref(decoded);
        let samples = &interleaved.samples()[..frames * channels];
        let scale = 1.0 / channels as f32;
        self.mono.clear();
        self.mono.extend(
            samples
                .chunks_exact(channels)
                .map(|frame| frame.iter().sum::<f32>() * scale),
        );
        &self.mono
    }
}

/// Packets an MP3 decoder needs before its output matches a decoder that
/// started at the beginning: the bit reservoir reaches back at most 511
/// bytes (two frames at 128 kbit/s) and the synthesis filterbank's memory is
/// shorter than a frame. Eight leaves a wide margin.
const MP3_PREROLL: usize = 8;

/// Samples per channel in an MPEG-1 layer III frame.
const MP3_FRAME: u64 = 1152;

/// The most packets we hold in memory to decode in two halves: an hour of
/// MP3 at 44.1 kHz is 138,000 packets, 40,000 is about 17 minutes. Longer
/// streams decode in one piece, to keep memory low.
const MAX_SPLIT_PACKETS: usize = 40_000;

/// One half of a stream split for decoding on two threads.
pub struct Half {
    decoder: Box<dyn Decoder>,
    packets: Vec<Packet>,
    skip: usize,
    mixer: Mixer,
}

impl Half {
    /// Decodes every packet, handing each mono chunk to `sink`; damaged
    /// packets are skipped.
    pub fn decode(mut self, mut sink: impl FnMut(&[f32])) {
        for (i, packet) in self.packets.iter().enumerate() {
            let Ok(decoded) = self.decoder.decode(packet) else {
                continue;
            };
            if i < self.skip || decoded.frames() == 0 || decoded.spec().channels.count() == 0 {
                continue;
            }
            sink(self.mixer.mix(decoded));
        }
    }
}

impl MonoDecoder {
    /// For an MP3 stream of reasonable length: its remaining packets split
    /// into two halves that decode independently (the second starts a few
    /// packets early and drops their output) and give, one after the other,
    /// the same samples as [`Self::next_chunk`]. `None` for other streams,
    /// which decode fast enough in one piece.
    pub fn split(&mut self) -> Result<Option<(Half, Half)>, AudioError> {
        let frames = self.params.n_frames.unwrap_or(u64::MAX);
        if self.params.codec != CODEC_TYPE_MP3 || frames / MP3_FRAME > MAX_SPLIT_PACKETS as u64 {
            return Ok(None);
        }
        let mut packets = Vec::new();
        // Read to the end; as in `next_chunk`, a damaged container ends the stream.
        while let Ok(packet) = self.format.next_packet() {
            if packet.track_id() == self.track_id {
                packets.push(packet);
            }
        }
        if packets.len() < 4 * MP3_PREROLL {
            return Ok(None);
        }
        let middle = packets.len() / 2;
        let tail = packets[middle - MP3_PREROLL..].to_vec();
        packets.truncate(middle);
        let make = || {
            symphonia::default::get_codecs()
                .make(&self.params, &DecoderOptions::default())
                .map_err(|e| {
                    AudioError::new(
                        &self.path,
                        AudioErrorKind::Unsupported(format!("codec: {e}")),
                    )
                })
        };
        let head = Half {
            decoder: make()?,
            packets,
            skip: 0,
            mixer: Mixer::default(),
        };
        let tail = Half {
            decoder: make()?,
            packets: tail,
            skip: MP3_PREROLL,
            mixer: Mixer::default(),
        };
        Ok(Some((head, tail)))
    }
}
