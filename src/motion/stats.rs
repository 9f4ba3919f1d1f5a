//! Normalisation statistics: the mean and standard deviation of every target
//! dimension over the training split, stored with a model (as JSON) so that
//! its outputs can be turned back into centimetres and radians.

use serde::{Deserialize, Serialize};

use super::dataset::Sequence;
use super::split::Part;
use super::spur;
use super::target::{MotionFeatures, Target};

/// Smallest standard deviation used to divide by; a dimension that hardly
/// varies is only centred, not blown up.
pub const MIN_STD: f32 = 1e-6;

/// What is wrong with statistics read back from JSON.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    /// The text is not valid statistics JSON.
    #[error("normalisation statistics: {0}")]
    Json(#[from] serde_json::Error),
    /// `mean` and `std` differ in length.
    #[error("normalisation statistics: `mean` has {mean} values but `std` has {std}")]
    Lengths {
        /// Length of `mean`.
        mean: usize,
        /// Length of `std`.
        std: usize,
    },
    /// A value is not finite, or a standard deviation is not positive.
    #[error("normalisation statistics: field `{field}[{index}]` is {value}")]
    Value {
        /// `mean` or `std`.
        field: &'static str,
        /// Index of the value.
        index: usize,
        /// The value.
        value: f32,
    },
}

/// Mean and standard deviation per dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Mean of each dimension.
    pub mean: Vec<f32>,
    /// Standard deviation of each dimension (population, at least [`MIN_STD`]).
    pub std: Vec<f32>,
}

impl Stats {
    /// Statistics of a set of rows, all of the same length (the dimensions).
    /// No rows give empty statistics.
    pub fn compute<R: AsRef<[f32]>>(rows: &[R]) -> Stats {
        let dims = rows.first().map_or(0, |r| r.as_ref().len());
        let n = rows.len() as f64;
        let mut mean = vec![0.0f64; dims];
        for row in rows {
            for (m, &v) in mean.iter_mut().zip(row.as_ref()) {
                *m += f64::from(v);
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0f64; dims];
        for row in rows {
            for ((s, &m), &v) in var.iter_mut().zip(&mean).zip(row.as_ref()) {
                *s += (f64::from(v) - m).powi(2);
            }
        }
        Stats {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std: var
                .iter()
                .map(|&s| ((s / n).sqrt() as f32).max(MIN_STD))
                .collect(),
        }
    }

    /// Number of dimensions.
    pub fn dims(&self) -> usize {
        self.mean.len()
    }

    /// Normalises a row in place: `(v - mean) / std`. Extra values beyond
    /// [`Stats::dims`] are left as they are.
    pub fn normalise(&self, row: &mut [f32]) {
        for ((v, &m), &s) in row.iter_mut().zip(&self.mean).zip(&self.std) {
            *v = (*v - m) / s;
        }
    }

    /// Undoes [`Stats::normalise`] in place: `v · std + mean`.
    pub fn denormalise(&self, row: &mut [f32]) {
        for ((v, &m), &s) in row.iter_mut().zip(&self.mean).zip(&self.std) {
            *v = *v * s + m;
        }
    }

    /// The statistics as JSON, to store with a model.
    pub fn to_json(&self) -> String {
        // A struct of two float vectors always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Statistics read back from [`Stats::to_json`]'s text, checked.
    pub fn from_json(text: &str) -> Result<Stats, StatsError> {
        let stats: Stats = serde_json::from_str(text)?;
        if stats.mean.len() != stats.std.len() {
            return Err(StatsError::Lengths {
                mean: stats.mean.len(),
                std: stats.std.len(),
            });
        }
        let bad = |field, values: &[f32], ok: fn(f32) -> bool| {
            values
                .iter()
                .position(|&v| !ok(v))
                .map(|index| StatsError::Value {
                    field,
                    index,
                    value: values[index],
                })
        };
        if let Some(err) = bad("mean", &stats.mean, f32::is_finite)
            .or_else(|| bad("std", &stats.std, |v| v.is_finite() && v > 0.0))
        {
            return Err(err);
        }
        Ok(stats)
    }
}

/// Statistics of the model's target ([`DIMS`](super::target::DIMS) values) over the
/// training part of `sequences`, spurs removed at [`spur::THRESHOLD_CM`].
pub fn training_stats(sequences: &[Sequence]) -> Stats {
    let rows: Vec<Target> = sequences
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Train)
        .flat_map(|s| MotionFeatures::new(s, Some(spur::THRESHOLD_CM)).targets())
        .collect();
    Stats::compute(&rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_std_per_dimension() {
        let rows = [[1.0, 10.0, 5.0], [3.0, 10.0, 7.0], [5.0, 10.0, 9.0]];
        let stats = Stats::compute(&rows);
        assert_eq!(stats.mean, [3.0, 10.0, 7.0]);
        let s = (8.0f32 / 3.0).sqrt();
        assert!((stats.std[0] - s).abs() < 1e-6 && (stats.std[2] - s).abs() < 1e-6);
        assert_eq!(stats.std[1], MIN_STD);
        let mut row = [5.0, 10.0, 7.0];
        stats.normalise(&mut row);
        assert!((row[0] - 2.0 / s).abs() < 1e-6 && row[1] == 0.0 && row[2] == 0.0);
        stats.denormalise(&mut row);
        assert!((row[0] - 5.0).abs() < 1e-5 && row[1] == 10.0 && row[2] == 7.0);
    }

    #[test]
    fn json_round_trips_and_bad_json_is_refused() {
        let stats = Stats::compute(&[[1.0, 2.0], [3.0, 6.0]]);
        assert_eq!(Stats::from_json(&stats.to_json()).unwrap(), stats);
        let short = r#"{"mean": [1.0, 2.0], "std": [1.0]}"#;
        assert!(matches!(
            Stats::from_json(short),
            Err(StatsError::Lengths { mean: 2, std: 1 })
        ));
        let zero = r#"{"mean": [1.0], "std": [0.0]}"#;
        let err = Stats::from_json(zero).unwrap_err().to_string();
        assert!(err.contains("std[0]"), "{err}");
        assert!(Stats::from_json(r#"{"mean": []}"#).is_err());
    }
}
