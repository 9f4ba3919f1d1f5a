//! Windowed FFT frames, as librosa's centred, zero-padded STFT takes them.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};

/// The STFT length librosa uses for mel spectra, onsets and tuning.
pub const N_FFT: usize = 2048;

/// A periodic Hann window, `w[n] = 0.5 - 0.5 cos(2 pi n / len)` (scipy's
/// `get_window("hann", len)`).
pub fn hann_periodic(len: usize) -> Vec<f32> {
    (0..len)
        .map(|n| (0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / len as f64).cos()) as f32)
        .collect()
}

/// A reusable real FFT of one length, fed one frame at a time.
pub struct FrameFft {
    fft: Arc<dyn RealToComplex<f32>>,
    input: Vec<f32>,
    output: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
}

impl FrameFft {
    /// An FFT of `n_fft` real samples, giving `n_fft / 2 + 1` bins.
    pub fn new(n_fft: usize) -> Self {
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(n_fft);
        let input = fft.make_input_vec();
        let output = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        Self {
            fft,
            input,
            output,
            scratch,
        }
    }

    /// The FFT length.
    pub fn len(&self) -> usize {
        self.input.len()
    }

    /// Whether the FFT has length zero (never, for a planned FFT).
    pub fn is_empty(&self) -> bool {
        self.input.is_empty()
    }

    /// The spectrum of `signal[centre - n_fft/2 .. centre + n_fft/2]`, with
    /// zeros outside the signal, multiplied by `window` (a boxcar if `None`).
    /// This is frame `t` of librosa's `stft(center=True, pad_mode="constant")`
    /// when `centre = t * hop`.
    pub fn centred(
        &mut self,
        signal: &[f32],
        centre: usize,
        window: Option<&[f32]>,
    ) -> &[Complex<f32>] {
        let n = self.input.len();
        let start = centre as isize - (n / 2) as isize;
        self.input.fill(0.0);
        let lo = (-start).max(0) as usize;
        let hi = ((signal.len() as isize - start).min(n as isize)).max(0) as usize;
        if lo < hi {
            let src = &signal[(start + lo as isize) as usize..(start + hi as isize) as usize];
            match window {
                Some(w) => {
                    for ((dst, &x), &wv) in self.input[lo..hi].iter_mut().zip(src).zip(&w[lo..hi]) {
                        *dst = x * wv;
                    }
                }
                None => self.input[lo..hi].copy_from_slice(src),
            }
        }
        self.transform()
    }

    /// The spectrum of `frame` (of exactly the FFT's length), as it is.
    pub fn spectrum(&mut self, frame: &[f32]) -> &[Complex<f32>] {
        self.input.copy_from_slice(frame);
        self.transform()
    }

    fn transform(&mut self) -> &[Complex<f32>] {
        // Lengths come from the plan itself, so the FFT cannot fail.
        self.fft
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .expect("buffers sized by the FFT plan");
        &self.output
    }
}
