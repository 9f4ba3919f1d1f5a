//! Time derivatives of a feature (`librosa.feature.delta`).

use super::Matrix;

/// The window of frames the derivative is fitted over (librosa's `width`).
pub const WIDTH: usize = 9;

/// The first-order delta of each column, as `librosa.feature.delta(x,
/// width=9, order=1, mode="interp")`: a Savitzky-Golay fit of a line over 9
/// frames, `d[t] = sum_{k=-4..4} k x[t+k] / 60`. At the edges the line fitted
/// to the first (last) 9 frames is used, so `d[0..4] = d[4]` and
/// `d[T-4..T] = d[T-5]`.
///
/// Needs at least [`WIDTH`] frames; with fewer it returns zeros.
pub fn delta(x: &Matrix) -> Matrix {
    let (frames, dims) = (x.rows(), x.cols());
    let mut out = Matrix::zeros(frames, dims);
    if frames < WIDTH {
        return out;
    }
    let half = WIDTH / 2;
    let norm: f32 = (1..=half).map(|k| 2 * k * k).sum::<usize>() as f32;
    for t in half..frames - half {
        for c in 0..dims {
            let mut acc = 0.0f32;
            for k in 1..=half {
                acc += k as f32 * (x.get(t + k, c) - x.get(t - k, c));
            }
            out.row_mut(t)[c] = acc / norm;
        }
    }
    let first = out.row(half).to_vec();
    let last = out.row(frames - half - 1).to_vec();
    for t in 0..half {
        out.row_mut(t).copy_from_slice(&first);
        out.row_mut(frames - 1 - t).copy_from_slice(&last);
    }
    out
}
