//! The paper's three temporal indexes (Table 2 of *Dance with Melody*).

use super::Matrix;
use super::beat::period_at;
use crate::stats::median_gap;

/// Names of the three temporal-index columns.
pub const NAMES: [&str; 3] = ["song_progress", "beat_onset", "beat_progress"];

/// The temporal indexes, frames x 3:
///
/// 1. progress through the song, `t / (T - 1)`, from 0 to 1;
/// 2. 1 on the first frame of each beat, else 0;
/// 3. progress within the current beat, `(t - b_k) / (b_{k+1} - b_k)` for
///    the beats `b_k <= t < b_{k+1}`, from 0 up to (not including) 1.
///
/// Before the first beat and after the last, the third index carries on
/// with the median gap between beats, so it keeps cycling through the
/// song's intro and ending. Fallback without beats (silence, or no pulse):
/// the second index is 0 throughout and the third cycles on a grid of
/// `bpm` (or 120 BPM if `bpm` is not positive) starting at frame 0.
pub fn temporal_indexes(frames: usize, beats: &[usize], bpm: f64) -> Matrix {
    let mut out = Matrix::zeros(frames, 3);
    let span = frames.saturating_sub(1).max(1) as f64;
    let times: Vec<f64> = beats.iter().map(|&b| b as f64).collect();
    let period = median_gap(&times).unwrap_or_else(|| period_at(bpm));
    let anchor = beats.first().copied().unwrap_or(0);
    let mut next = 0; // index of the first beat after frame t
    for t in 0..frames {
        while next < beats.len() && beats[next] <= t {
            next += 1;
        }
        let phase = if next > 0 && next < beats.len() {
            let (b0, b1) = (beats[next - 1], beats[next]);
            (t - b0) as f64 / (b1 - b0) as f64
        } else {
            let origin = if next == 0 { anchor } else { beats[next - 1] } as f64;
            ((t as f64 - origin) / period).rem_euclid(1.0)
        };
        let row = out.row_mut(t);
        row[0] = (t as f64 / span) as f32;
        row[1] = if next > 0 && beats[next - 1] == t {
            1.0
        } else {
            0.0
        };
        row[2] = phase as f32;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexes_follow_the_beats() {
        let t = temporal_indexes(21, &[4, 8, 14], 0.0);
        assert_eq!(t.get(0, 0), 0.0);
        assert_eq!(t.get(20, 0), 1.0);
        let onsets: Vec<usize> = (0..21).filter(|&r| t.get(r, 1) == 1.0).collect();
        assert_eq!(onsets, [4, 8, 14]);
        // Within beats: progress from the beat to the next.
        assert_eq!(t.get(4, 2), 0.0);
        assert_eq!(t.get(6, 2), 0.5);
        assert!((t.get(9, 2) - 1.0 / 6.0).abs() < 1e-6);
        // Before the first beat and after the last: the median gap (5 frames).
        assert!((t.get(2, 2) - 0.6).abs() < 1e-6);
        assert!((t.get(17, 2) - 0.6).abs() < 1e-6);
        assert_eq!(t.get(19, 2), 0.0);
    }

    #[test]
    fn no_beats_fall_back_to_the_tempo_grid() {
        let t = temporal_indexes(30, &[], 150.0);
        assert!((0..30).all(|r| t.get(r, 1) == 0.0));
        // 150 BPM is 10 frames a beat.
        assert_eq!(t.get(10, 2), 0.0);
        assert!((t.get(13, 2) - 0.3).abs() < 1e-6);
    }
}
