//! Order statistics, one convention each, for every stage: the median, the
//! upper median and the nearest-rank quantile; the mean and spread; and
//! where between its samples a sampled curve peaks.
//!
//! They sort the slice they are given in place (callers pass a scratch
//! copy), order by `total_cmp` and return `None` for no values; callers
//! that must skip non-finite values filter them first.

/// A value that sorts by `total_cmp`: `f32` and `f64`.
pub trait Sample: Copy {
    /// `total_cmp` of the float type.
    fn order(&self, other: &Self) -> std::cmp::Ordering;
}

impl Sample for f32 {
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.total_cmp(other)
    }
}

impl Sample for f64 {
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.total_cmp(other)
    }
}

/// The mean and the (population) standard deviation; zeros for no values.
pub fn mean_and_spread(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// The median: the middle value, or for an even count the mean of the two
/// middle ones (numpy's and librosa's convention).
pub fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    })
}

/// The median gap between consecutive values (beat times, say), or `None`
/// with fewer than two.
pub fn median_gap(values: &[f64]) -> Option<f64> {
    let mut gaps: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).collect();
    median(&mut gaps)
}

/// The upper median: the value at index `n / 2` of the sorted values, so for
/// an even count the higher of the two middle ones, and always one of the
/// values. The armature fit measures its bone lengths so; changing the
/// convention would move every fitted rig.
pub fn upper_median<T: Sample>(values: &mut [T]) -> Option<T> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(T::order);
    Some(values[values.len() / 2])
}

/// The `q`-quantile (0 to 1) by nearest rank: the sorted value at index
/// `round((n - 1) q)`, always one of the values (no interpolation).
pub fn quantile<T: Sample>(values: &mut [T], q: f64) -> Option<T> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(T::order);
    let at = ((values.len() - 1) as f64 * q).round() as usize;
    Some(values[at.min(values.len() - 1)])
}

/// Where between samples a sampled curve peaks, for a sample `y1` no lower
/// than its neighbours `y0` and `y2`: the offset (-0.5 to 0.5 samples) of the
/// vertex of the parabola through the three; 0 where they do not bend down.
pub fn parabolic_peak(y0: f64, y1: f64, y2: f64) -> f64 {
    let curve = y0 - 2.0 * y1 + y2;
    if curve < 0.0 {
        (0.5 * (y0 - y2) / curve).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conventions() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
        assert_eq!(upper_median(&mut [4.0f32, 1.0, 2.0, 3.0]), Some(3.0));
        assert_eq!(upper_median(&mut [5.0f64]), Some(5.0));
        let mut v: Vec<f64> = (0..=100).map(f64::from).rev().collect();
        assert_eq!(quantile(&mut v, 0.02), Some(2.0));
        assert_eq!(quantile(&mut v, 1.0), Some(100.0));
        assert_eq!(quantile(&mut [1.0f32, 2.0], 0.5), Some(2.0));
        assert_eq!(quantile::<f64>(&mut [], 0.5), None);
    }
}
