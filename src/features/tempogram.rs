//! The autocorrelation tempogram (`librosa.feature.tempogram`).

use super::Matrix;
use super::stft::hann_periodic;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;

/// The tempogram window in frames (librosa's `win_length` default), about 15 s.
pub const WIN: usize = 384;

/// The local autocorrelation of the onset envelope, frames x `win` lags, as
/// `librosa.feature.tempogram(onset_envelope=env, win_length=win,
/// center=True, window="hann", norm=np.inf)`.
///
/// The envelope is padded by `win / 2` frames on each side with a linear ramp
/// down to zero; frame `t` is `e[t .. t + win]` times a periodic Hann window;
/// its linear autocorrelation is taken through an FFT of `2 win` points (in
/// double precision: the longest lags are tiny, and single precision would
/// bury them in rounding noise); each
/// frame is divided by its largest value (lag 0), unless that is zero. Lag `k`
/// frames corresponds to `60 * 25 / k` beats per minute.
pub fn tempogram(onset: &[f32], win: usize) -> Matrix {
    let mut out = Matrix::zeros(onset.len(), win);
    for_each_frame(onset, win, |t, ac| out.row_mut(t).copy_from_slice(ac));
    out
}

/// The tempogram of [`tempogram`] averaged over all frames, without storing
/// it (what `librosa.feature.tempo` uses).
pub fn mean_tempogram(onset: &[f32], win: usize) -> Vec<f64> {
    let mut sum = vec![0.0f64; win];
    for_each_frame(onset, win, |_, ac| {
        for (s, &a) in sum.iter_mut().zip(ac) {
            *s += f64::from(a);
        }
    });
    let n = onset.len().max(1) as f64;
    sum.iter().map(|s| s / n).collect()
}

fn for_each_frame(onset: &[f32], win: usize, mut f: impl FnMut(usize, &[f32])) {
    let frames = onset.len();
    if frames == 0 || win == 0 {
        return;
    }
    let pad = win / 2;
    let mut padded = vec![0.0f32; frames + 2 * pad];
    let (first, last) = (onset[0], onset[frames - 1]);
    for i in 0..pad {
        padded[i] = first * i as f32 / pad as f32;
        padded[frames + pad + i] = last * (pad - 1 - i) as f32 / pad as f32;
    }
    padded[pad..pad + frames].copy_from_slice(onset);
    let window: Vec<f64> = hann_periodic(win).into_iter().map(f64::from).collect();
    let n = 2 * win;
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(n);
    let inverse = planner.plan_fft_inverse(n);
    let mut frame = forward.make_input_vec();
    let mut spectrum = forward.make_output_vec();
    let mut lags = inverse.make_output_vec();
    let mut scratch =
        vec![Complex::new(0.0, 0.0); forward.get_scratch_len().max(inverse.get_scratch_len())];
    let mut ac = vec![0.0f32; win];
    for t in 0..frames {
        for ((dst, &x), &w) in frame.iter_mut().zip(&padded[t..t + win]).zip(&window) {
            *dst = f64::from(x) * w;
        }
        frame[win..].fill(0.0);
        // Lengths come from the plans themselves, so the FFTs cannot fail.
        forward
            .process_with_scratch(&mut frame, &mut spectrum, &mut scratch)
            .expect("buffers sized by the FFT plan");
        for s in spectrum.iter_mut() {
            *s = Complex::new(s.norm_sqr(), 0.0);
        }
        inverse
            .process_with_scratch(&mut spectrum, &mut lags, &mut scratch)
            .expect("buffers sized by the FFT plan");
        let peak = lags[..win].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, &l) in ac.iter_mut().zip(&lags[..win]) {
            *a = if peak > f64::from(f32::MIN_POSITIVE) {
                (l / peak) as f32
            } else {
                (l / n as f64) as f32
            };
        }
        f(t, &ac);
    }
}
