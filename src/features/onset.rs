//! Onset strength (`librosa.onset.onset_strength`).

use super::Matrix;

/// The spectral-flux onset envelope of a mel spectrogram in dB, as
/// `librosa.onset.onset_strength(S=mel_db, lag=1, max_size=1,
/// aggregate=np.mean, center=True)` at n_fft 2048, hop 882:
/// `o[j] = mean_m max(0, D[j+1][m] - D[j][m])`, shifted right by
/// `lag + n_fft / (2 hop)` = 2 frames to centre it, so `env[0] = env[1] = 0`
/// and `env[t] = o[t-2]`. The result has one value per frame.
pub fn onset_strength(mel_db: &Matrix) -> Vec<f32> {
    const SHIFT: usize = 2;
    let frames = mel_db.rows();
    let bands = mel_db.cols() as f32;
    let mut env = vec![0.0f32; frames];
    for (t, e) in env.iter_mut().enumerate().skip(SHIFT) {
        let (prev, next) = (mel_db.row(t - SHIFT), mel_db.row(t - SHIFT + 1));
        *e = next
            .iter()
            .zip(prev)
            .map(|(n, p)| (n - p).max(0.0))
            .sum::<f32>()
            / bands;
    }
    env
}
