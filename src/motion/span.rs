//! Where a capture's frames may fall in its song.
//!
//! A dataset's `config.json` says which frames of the song the dance covers
//! (`start_position` to `end_position`, 25 a second). The paper's captures
//! hold a little fewer frames than that span, and their dancers drift
//! against the music's bars as if their clock ran that much fast
//! (docs/choreography.md). The dataset is read frame on frame from the
//! span's start (the model, the unit library, the evaluation); [`Span`] is
//! the other reading, the capture's frames spread evenly over the span
//! (captured frame `i` on music frame `start + i * span / frames`), which
//! `analyze-styles` reports beside it. A capture of its span's length, as
//! `import-capture` writes them, reads the same either way.

/// How a capture's frames lie in its song's frames (both 25 a second).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// Music frame of the first captured frame.
    pub start: f64,
    /// Music frames a captured frame spans: the song's span over the frames
    /// captured (1 where they agree, or where either is empty).
    pub rate: f64,
}

impl Span {
    /// `frames` captured over music frames `start` to `end`.
    pub fn new(start: usize, end: usize, frames: usize) -> Span {
        let span = end.saturating_sub(start);
        let rate = if span == 0 || frames == 0 {
            1.0
        } else {
            span as f64 / frames as f64
        };
        Span {
            start: start as f64,
            rate,
        }
    }

    /// The captured frame (fractional) at music frame `t`.
    pub fn capture_frame(&self, t: f64) -> f64 {
        (t - self.start) / self.rate
    }

    /// The music frame (fractional) of captured frame `i`.
    pub fn music_frame(&self, i: f64) -> f64 {
        self.start + i * self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_capture_is_spread_over_its_span() {
        // 1,000 frames captured over music frames 150 to 1,160.
        let s = Span::new(150, 1160, 1000);
        assert!((s.rate - 1.01).abs() < 1e-12);
        assert_eq!(s.music_frame(0.0), 150.0);
        assert!((s.music_frame(1000.0) - 1160.0).abs() < 1e-9);
        assert!((s.capture_frame(655.0) - 500.0).abs() < 1e-9);
        assert!((s.capture_frame(s.music_frame(321.5)) - 321.5).abs() < 1e-9);
    }

    #[test]
    fn a_capture_of_its_span_or_without_one_falls_frame_on_frame() {
        for s in [
            Span::new(40, 140, 100),
            Span::new(40, 40, 100),
            Span::new(40, 140, 0),
        ] {
            assert_eq!(s.rate, 1.0);
            assert_eq!(s.capture_frame(90.0), 50.0);
        }
    }
}
