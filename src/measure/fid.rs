//! Feature distributions: the AIST++ kinetic features of a motion clip, the
//! Fréchet distance between two sets of clip features (FID_k, FID_g) and
//! the diversity of a set (Div_k, Div_g).
//!
//! As in Bailando's evaluation, both sets are first normalised with the mean
//! and standard deviation of the reference set ([`Normaliser`]); the Fréchet
//! distance of the Gaussians fitted to them is then
//! `|μ_a − μ_b|² + tr(Σ_a + Σ_b − 2 (Σ_a^½ Σ_b Σ_a^½)^½)` (the trace of
//! `(Σ_a Σ_b)^½` computed through the symmetric form), with the square roots
//! from nalgebra's symmetric eigen decomposition.

use nalgebra::{DMatrix, DVector};

use crate::features::FPS;

use crate::skeleton::Joints;

/// Number of kinetic features: three per joint.
pub const KINETIC_DIMS: usize = 3 * crate::skeleton::joint::JOINTS;

/// Frames either side of a frame the kinetic velocities span (AIST++'s
/// sliding window of 2).
pub const KINETIC_WINDOW: usize = 2;

/// The kinetic features of a clip in cm: per joint, the mean horizontal and
/// vertical kinetic energy per unit mass (`½ v²`, m²/s²) and the mean
/// acceleration magnitude (m/s²). Velocities and accelerations are central
/// differences over ±[`KINETIC_WINDOW`] frames (the mean of the frame
/// velocities in that window), y up. Zeros for a clip too short to have any.
pub fn kinetic_features(poses: &[Joints]) -> Vec<f64> {
    let w = KINETIC_WINDOW;
    let joints = poses.first().map_or(0, |p| p.len());
    let mut out = vec![0.0; 3 * joints];
    if poses.len() <= 2 * w {
        return out;
    }
    let span = (2 * w) as f64 / FPS;
    let half = w as f64 / FPS;
    let count = (poses.len() - 2 * w) as f64;
    for t in w..poses.len() - w {
        for j in 0..joints {
            let (before, here, after) = (poses[t - w][j], poses[t][j], poses[t + w][j]);
            let metres = |k: usize, p: [f32; 3]| f64::from(p[k]) / 100.0;
            let v: [f64; 3] =
                std::array::from_fn(|k| (metres(k, after) - metres(k, before)) / span);
            let a: [f64; 3] = std::array::from_fn(|k| {
                (metres(k, after) - 2.0 * metres(k, here) + metres(k, before)) / (half * half)
            });
            out[3 * j] += 0.5 * (v[0] * v[0] + v[2] * v[2]) / count;
            out[3 * j + 1] += 0.5 * v[1] * v[1] / count;
            out[3 * j + 2] += (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() / count;
        }
    }
    out
}

/// Cuts a motion into consecutive clips of `len` frames, dropping a shorter
/// rest; the whole motion is one clip when it is shorter than `len` but not
/// empty.
pub fn clips(poses: &[Joints], len: usize) -> Vec<&[Joints]> {
    if poses.len() < len {
        return if poses.is_empty() {
            Vec::new()
        } else {
            vec![poses]
        };
    }
    poses.chunks_exact(len.max(1)).collect()
}

/// Per-dimension standardisation by a reference set's mean and standard
/// deviation (a dimension that does not vary is only centred).
#[derive(Clone, Debug)]
pub struct Normaliser {
    mean: Vec<f64>,
    std: Vec<f64>,
}

impl Normaliser {
    /// The mean and standard deviation of a reference set of feature vectors.
    pub fn new(reference: &[Vec<f64>]) -> Normaliser {
        let dims = reference.first().map_or(0, Vec::len);
        let n = reference.len().max(1) as f64;
        let mean: Vec<f64> = (0..dims)
            .map(|d| reference.iter().map(|f| f[d]).sum::<f64>() / n)
            .collect();
        let std = (0..dims)
            .map(|d| {
                let var = reference
                    .iter()
                    .map(|f| (f[d] - mean[d]).powi(2))
                    .sum::<f64>()
                    / n;
                if var.sqrt() > 1e-10 { var.sqrt() } else { 1.0 }
            })
            .collect();
        Normaliser { mean, std }
    }

    /// A set standardised.
    pub fn apply(&self, set: &[Vec<f64>]) -> Vec<Vec<f64>> {
        set.iter()
            .map(|f| {
                f.iter()
                    .zip(self.mean.iter().zip(&self.std))
                    .map(|(v, (m, s))| (v - m) / s)
                    .collect()
            })
            .collect()
    }
}

/// Mean vector and sample covariance (divided by `n − 1`) of a set.
fn moments(set: &[Vec<f64>]) -> (DVector<f64>, DMatrix<f64>) {
    let dims = set[0].len();
    let n = set.len();
    let data = DMatrix::from_fn(n, dims, |i, d| set[i][d]);
    let mean = DVector::from_fn(dims, |d, _| data.column(d).mean());
    let mut centred = data;
    for mut row in centred.row_iter_mut() {
        row -= mean.transpose();
    }
    let cov = centred.transpose() * &centred / (n - 1) as f64;
    (mean, cov)
}

/// The square root of a symmetric positive semi-definite matrix, negative
/// eigenvalues (rounding) taken as 0.
fn sqrt_psd(m: DMatrix<f64>) -> DMatrix<f64> {
    let eigen = m.symmetric_eigen();
    let roots = eigen.eigenvalues.map(|l| l.max(0.0).sqrt());
    &eigen.eigenvectors * DMatrix::from_diagonal(&roots) * eigen.eigenvectors.transpose()
}

/// The Fréchet distance between the Gaussians fitted to two sets of feature
/// vectors of the same dimension; `None` when either set has fewer than two
/// vectors (no covariance).
pub fn frechet_distance(a: &[Vec<f64>], b: &[Vec<f64>]) -> Option<f64> {
    if a.len() < 2 || b.len() < 2 || a[0].len() != b[0].len() {
        return None;
    }
    let (mu_a, cov_a) = moments(a);
    let (mu_b, cov_b) = moments(b);
    let root_a = sqrt_psd(cov_a.clone());
    let middle = &root_a * &cov_b * &root_a;
    // Symmetrise against rounding before the eigen decomposition.
    let middle = (&middle + middle.transpose()) * 0.5;
    let cross: f64 = middle
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt())
        .sum();
    let d = (mu_a - mu_b).norm_squared() + cov_a.trace() + cov_b.trace() - 2.0 * cross;
    Some(d.max(0.0))
}

/// Diversity of a set: the mean Euclidean distance between all pairs of its
/// vectors (0 for fewer than two).
pub fn diversity(set: &[Vec<f64>]) -> f64 {
    let mut total = 0.0;
    let mut pairs = 0usize;
    for (i, a) in set.iter().enumerate() {
        for b in &set[i + 1..] {
            total += a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt();
            pairs += 1;
        }
    }
    if pairs == 0 {
        0.0
    } else {
        total / pairs as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::JOINTS;

    fn set(seed: u64, n: usize, dims: usize, shift: f64) -> Vec<Vec<f64>> {
        // A small deterministic generator: enough spread for a covariance.
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n)
            .map(|_| (0..dims).map(|_| next() + shift).collect())
            .collect()
    }

    #[test]
    fn identical_sets_are_at_distance_zero() {
        let a = set(1, 40, 6, 0.0);
        let d = frechet_distance(&a, &a).unwrap();
        assert!(d.abs() < 1e-9, "{d}");
        // Also with fewer vectors than dimensions (a singular covariance).
        let b = set(2, 5, 12, 0.0);
        assert!(frechet_distance(&b, &b).unwrap().abs() < 1e-9);
    }

    #[test]
    fn the_distance_of_two_gaussians_has_its_closed_form() {
        // Diagonal covariances: d = |Δμ|² + Σ (σa − σb)².
        let a: Vec<Vec<f64>> = vec![
            vec![1.0, 0.0],
            vec![-1.0, 0.0],
            vec![0.0, 2.0],
            vec![0.0, -2.0],
        ];
        let b: Vec<Vec<f64>> = a
            .iter()
            .map(|v| vec![3.0 * v[0] + 5.0, v[1] / 2.0])
            .collect();
        // Sample variances: a (2/3, 8/3); b (6, 2/3).
        let (sa, sb) = ([2.0f64 / 3.0, 8.0 / 3.0], [6.0f64, 2.0 / 3.0]);
        let expected =
            25.0 + (sa[0].sqrt() - sb[0].sqrt()).powi(2) + (sa[1].sqrt() - sb[1].sqrt()).powi(2);
        let d = frechet_distance(&a, &b).unwrap();
        assert!((d - expected).abs() < 1e-9, "{d} vs {expected}");
        // A mean shift alone adds its squared length.
        let c = set(3, 30, 4, 0.0);
        let shifted: Vec<Vec<f64>> = c
            .iter()
            .map(|v| v.iter().map(|x| x + 1.0).collect())
            .collect();
        assert!((frechet_distance(&c, &shifted).unwrap() - 4.0).abs() < 1e-9);
        assert_eq!(frechet_distance(&c[..1], &c), None);
    }

    #[test]
    fn diversity_is_the_mean_pairwise_distance() {
        let s = vec![vec![0.0, 0.0], vec![3.0, 4.0], vec![0.0, 0.0]];
        assert!((diversity(&s) - 10.0 / 3.0).abs() < 1e-12);
        assert_eq!(diversity(&s[..1]), 0.0);
        let n = Normaliser::new(&[vec![1.0, 5.0], vec![3.0, 5.0]]);
        assert_eq!(n.apply(&[vec![3.0, 6.0]]), [vec![1.0, 1.0]]);
    }

    #[test]
    fn kinetic_features_of_a_constant_horizontal_drift() {
        // Every joint moves 2 cm a frame along x: 0.5 m/s, no acceleration.
        let poses: Vec<Joints> = (0..30)
            .map(|t| [[2.0 * t as f32, 90.0, 0.0]; JOINTS])
            .collect();
        let f = kinetic_features(&poses);
        assert_eq!(f.len(), KINETIC_DIMS);
        for j in 0..JOINTS {
            assert!((f[3 * j] - 0.125).abs() < 1e-9, "{}", f[3 * j]);
            assert!(f[3 * j + 1].abs() < 1e-12 && f[3 * j + 2].abs() < 1e-6);
        }
        assert_eq!(clips(&poses, 12).len(), 2);
        assert_eq!(clips(&poses[..5], 12).len(), 1);
    }
}
