//! Streaming sample-rate conversion with rubato's FFT resampler.

use rubato::{FftFixedIn, Resampler};

/// Input chunk length handed to rubato; with 2 sub-chunks this gives the
/// resampler's FFT size of about 2048 input samples.
const CHUNK: usize = 4096;

/// Converts a mono stream from one rate to another, chunk by chunk.
///
/// The output is aligned with the input (rubato's delay removed) and has
/// `ceil(n_in * to / from)` samples, the length `librosa.load` returns.
pub struct StreamResampler {
    inner: Option<FftFixedIn<f32>>,
    from: u32,
    to: u32,
    pending: Vec<f32>,
    scratch: Vec<Vec<f32>>,
    skip: usize,
    consumed: u64,
    out: Vec<f32>,
}

impl StreamResampler {
    /// A resampler from `from` Hz to `to` Hz; equal rates pass samples through.
    pub fn new(from: u32, to: u32) -> Result<Self, String> {
        let inner = if from == to {
            None
        } else {
            let r = FftFixedIn::<f32>::new(from as usize, to as usize, CHUNK, 2, 1)
                .map_err(|e| format!("cannot resample from {from} Hz: {e}"))?;
            Some(r)
        };
        let skip = inner.as_ref().map_or(0, |r| r.output_delay());
        let scratch = vec![vec![
            0.0;
            inner.as_ref().map_or(0, |r| r.output_frames_max())
        ]];
        Ok(Self {
            inner,
            from,
            to,
            pending: Vec::new(),
            scratch,
            skip,
            consumed: 0,
            out: Vec::new(),
        })
    }

    /// Feeds more input samples.
    pub fn push(&mut self, samples: &[f32]) {
        self.consumed += samples.len() as u64;
        if self.inner.is_none() {
            self.out.extend_from_slice(samples);
            return;
        }
        self.pending.extend_from_slice(samples);
        let mut start = 0;
        while self.pending.len() - start >= self.input_needed() {
            let n = self.input_needed();
            let block = self.pending[start..start + n].to_vec();
            self.process(Some(&block));
            start += n;
        }
        self.pending.drain(..start);
    }

    /// The output so far; [`Self::finish`] only appends to it (or trims
    /// what the final flush produced past the end).
    pub fn output(&self) -> &[f32] {
        &self.out
    }

    /// Flushes the stream and returns every output sample.
    pub fn finish(mut self) -> Vec<f32> {
        let wanted = (self.consumed * u64::from(self.to)).div_ceil(u64::from(self.from)) as usize;
        if self.inner.is_some() {
            let rest = std::mem::take(&mut self.pending);
            self.process(Some(&rest));
            while self.out.len() < wanted {
                self.process(None);
            }
        }
        self.out.resize(wanted, 0.0);
        self.out
    }

    fn input_needed(&self) -> usize {
        self.inner.as_ref().map_or(0, |r| r.input_frames_next())
    }

    fn process(&mut self, input: Option<&[f32]>) {
        let Some(r) = self.inner.as_mut() else { return };
        let result = match input {
            Some(block) if block.len() == r.input_frames_next() => {
                r.process_into_buffer(&[block], &mut self.scratch, None)
            }
            Some(block) => r.process_partial_into_buffer(Some(&[block]), &mut self.scratch, None),
            None => r.process_partial_into_buffer(None::<&[&[f32]]>, &mut self.scratch, None),
        };
        // The buffers are sized from the resampler itself, so this cannot fail.
        let (_, written) = result.expect("rubato buffers sized by the resampler");
        let produced = &self.scratch[0][..written];
        let skipped = self.skip.min(produced.len());
        self.skip -= skipped;
        self.out.extend_from_slice(&produced[skipped..]);
    }
}
