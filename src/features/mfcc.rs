//! Mel-frequency cepstral coefficients (`librosa.feature.mfcc`).

use super::Matrix;

/// Coefficients librosa keeps by default (`n_mfcc`).
pub const N_MFCC: usize = 20;

/// MFCC from a mel spectrogram in dB (frames x bands), as
/// `librosa.feature.mfcc(S=mel_db, n_mfcc, dct_type=2, norm="ortho", lifter=0)`:
/// the orthonormal DCT-II over the bands,
/// `c_k = sqrt(2/M) sum_m D[m] cos(pi k (2m + 1) / 2M)`, with `c_0` further
/// scaled by `1/sqrt(2)`.
pub fn mfcc(mel_db: &Matrix, n_mfcc: usize) -> Matrix {
    let bands = mel_db.cols();
    let basis: Vec<f32> = (0..n_mfcc)
        .flat_map(|k| {
            let scale = (2.0 / bands as f64).sqrt() * if k == 0 { 0.5f64.sqrt() } else { 1.0 };
            (0..bands).map(move |m| {
                let angle = std::f64::consts::PI * (k * (2 * m + 1)) as f64 / (2 * bands) as f64;
                (scale * angle.cos()) as f32
            })
        })
        .collect();
    let mut out = Matrix::zeros(mel_db.rows(), n_mfcc);
    for t in 0..mel_db.rows() {
        let row = mel_db.row(t);
        for (k, o) in out.row_mut(t).iter_mut().enumerate() {
            *o = basis[k * bands..(k + 1) * bands]
                .iter()
                .zip(row)
                .map(|(b, d)| b * d)
                .sum();
        }
    }
    out
}
