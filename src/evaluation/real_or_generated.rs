//! The real-or-generated test: can a classifier tell a method's dances from
//! the real ones? Clips of the exported armature ([`crate::measure::tells`]),
//! labelled real or generated, each song's clips scored by classifiers
//! trained on the other songs' (leave one song out): a linear one (logistic
//! regression on standardised features, L2 penalty `1 / C` with C = 0.1) and
//! a non-linear one (a random forest of 100 trees, seeded). Where the songs
//! carry real clips with white noise added, the classifiers also learn
//! those as generated, and the held-out song's noisy clips are the control
//! ([`Noise`]): a dance must not pass by shaking. Its balanced
//! accuracy (the mean of the shares of real and of generated clips called
//! right) is 0.5 where the classifier cannot tell, 1.0 where it always can.
//! Pure functions of the clips: the runner ([`super::evaluate`]) gathers
//! them.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use serde::Serialize;
use smartcore::ensemble::random_forest_classifier::{
    RandomForestClassifier, RandomForestClassifierParameters,
};
use smartcore::linalg::basic::arrays::Array;
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::linear::logistic_regression::{LogisticRegression, LogisticRegressionParameters};

use crate::measure::tells::{Tell, feature_names};
use crate::stats::mean_and_spread;

/// Frames of a clip: 10 s at 25 fps.
pub const CLIP_FRAMES: usize = 250;

/// Frames from one clip to the next: 5 s.
pub const HOP_FRAMES: usize = 125;

/// The logistic regression's inverse penalty.
pub const C: f64 = 0.1;

/// Trees of the random forest.
pub const TREES: u16 = 100;

/// The features that weigh most in the report.
pub const TOP_FEATURES: usize = 8;

/// Real clips are 1, generated ones 0.
const REAL: u32 = 1;
const GENERATED: u32 = 0;

/// One song's clips: the real dance's and a method's.
#[derive(Clone, Debug, Default)]
pub struct SongClips {
    /// The song's sequence name.
    pub name: String,
    /// Features of the real dance's clips.
    pub real: Vec<Vec<f64>>,
    /// Features of the generated dance's clips.
    pub generated: Vec<Vec<f64>>,
    /// Features of the real dance's clips with white noise added: the
    /// control, never trained on (may be empty).
    pub noisy: Vec<Vec<f64>>,
}

/// How well one classifier tells.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Told {
    /// Balanced accuracy over every song's clips, each scored by the
    /// classifier trained without its song.
    pub pooled: f64,
    /// Balanced accuracy per song, in the songs' order.
    pub songs: Vec<f64>,
}

/// A feature that weighs in the linear classifier trained on every song.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Weight {
    /// The feature ([`feature_names`]).
    pub name: String,
    /// Its weight on the standardised feature: above 0 it speaks for real.
    pub weight: f64,
    /// Its mean over the real clips.
    pub real: f64,
    /// Its mean over the generated clips.
    pub generated: f64,
}

/// A named tell, real against generated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TellValue {
    /// Its name ([`Tell::name`]).
    pub name: String,
    /// Over the real clips.
    pub real: f64,
    /// Over the generated clips.
    pub generated: f64,
    /// How near real it must come, as a share of real.
    pub within: f64,
}

impl TellValue {
    /// Generated over real, minus one (0.1: 10 % above real).
    pub fn off(&self) -> f64 {
        if self.real == 0.0 {
            0.0
        } else {
            self.generated / self.real - 1.0
        }
    }
}

/// The white-noise control, for one classifier: how often it calls real
/// clips generated, clean and with white noise added. A test that noise
/// could fool calls the noisy clips generated less often.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Noise {
    /// Share of the clean real clips called generated.
    pub clean: f64,
    /// Share of the noisy real clips called generated.
    pub noisy: f64,
}

/// The test's result for one method.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Detection {
    /// The songs' names, in order.
    pub songs: Vec<String>,
    /// Clips per side (real, generated) over all songs.
    pub clips: (usize, usize),
    /// The linear classifier.
    pub linear: Told,
    /// The random forest.
    pub forest: Told,
    /// The white-noise control of each classifier (linear, forest), where
    /// the songs have noisy clips.
    pub noise: Option<(Noise, Noise)>,
    /// The features that weigh most, heaviest first.
    pub weights: Vec<Weight>,
    /// The named tells.
    pub tells: Vec<TellValue>,
}

impl Detection {
    /// The better of the two classifiers' pooled balanced accuracy: what a
    /// viewer's classifier does.
    pub fn pooled(&self) -> f64 {
        self.linear.pooled.max(self.forest.pooled)
    }

    /// Per song, the better of the two classifiers'.
    pub fn per_song(&self) -> Vec<f64> {
        self.linear
            .songs
            .iter()
            .zip(&self.forest.songs)
            .map(|(a, b)| a.max(*b))
            .collect()
    }
}

/// Why the test could not run.
#[derive(Debug, thiserror::Error)]
pub enum DetectionError {
    /// Fewer than two songs have clips of both kinds.
    #[error("the real-or-generated test needs two songs with clips of both kinds, got {0}")]
    TooFew(usize),
    /// A classifier failed to train or predict.
    #[error("the real-or-generated classifier failed: {0}")]
    Classifier(String),
}

/// Counts of a classifier's calls: real clips called real, and generated
/// clips called generated, of how many; noisy real clips called generated,
/// of how many.
#[derive(Clone, Copy, Debug, Default)]
struct Calls {
    real_right: usize,
    real: usize,
    generated_right: usize,
    generated: usize,
    noisy_caught: usize,
    noisy: usize,
}

impl Calls {
    fn add(&mut self, truth: u32, called: u32) {
        if truth == REAL {
            self.real += 1;
            self.real_right += usize::from(called == REAL);
        } else {
            self.generated += 1;
            self.generated_right += usize::from(called == GENERATED);
        }
    }

    fn merge(&mut self, other: Calls) {
        self.real_right += other.real_right;
        self.real += other.real;
        self.generated_right += other.generated_right;
        self.generated += other.generated;
        self.noisy_caught += other.noisy_caught;
        self.noisy += other.noisy;
    }

    fn noise(&self) -> Noise {
        let share = |part: usize, of: usize| part as f64 / of.max(1) as f64;
        Noise {
            clean: share(self.real - self.real_right, self.real),
            noisy: share(self.noisy_caught, self.noisy),
        }
    }

    fn balanced_accuracy(&self) -> f64 {
        let share = |right: usize, of: usize| right as f64 / of.max(1) as f64;
        (share(self.real_right, self.real) + share(self.generated_right, self.generated)) / 2.0
    }
}

/// Each feature's mean and standard deviation over `rows` (1 where it does
/// not vary, so that it standardises to 0).
fn standardiser(rows: &[&Vec<f64>]) -> Vec<(f64, f64)> {
    let p = rows.first().map_or(0, |r| r.len());
    (0..p)
        .map(|j| {
            let column: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            let (mean, sd) = mean_and_spread(&column);
            (mean, if sd > 1e-12 { sd } else { 1.0 })
        })
        .collect()
}

fn standardised(rows: &[&Vec<f64>], by: &[(f64, f64)]) -> Vec<Vec<f64>> {
    rows.iter()
        .map(|r| r.iter().zip(by).map(|(v, (m, s))| (v - m) / s).collect())
        .collect()
}

fn matrix(rows: &[Vec<f64>]) -> Result<DenseMatrix<f64>, DetectionError> {
    DenseMatrix::from_2d_vec(&rows.to_vec()).map_err(|e| DetectionError::Classifier(e.to_string()))
}

/// The labelled rows of `songs`: real clips, then generated ones.
fn labelled<'a>(songs: impl Iterator<Item = &'a SongClips>) -> (Vec<&'a Vec<f64>>, Vec<u32>) {
    let mut rows = Vec::new();
    let mut labels = Vec::new();
    for s in songs {
        rows.extend(s.real.iter());
        labels.extend(std::iter::repeat_n(REAL, s.real.len()));
        rows.extend(s.generated.iter());
        labels.extend(std::iter::repeat_n(GENERATED, s.generated.len()));
    }
    (rows, labels)
}

/// The rows a classifier trains on: [`labelled`]'s, and where the songs
/// have noisy clips, those too as generated (jitter is not realism: a dance
/// must not pass by shaking), with as many of the real clips again, so
/// that the two sides stay even.
fn training<'a>(songs: &[&'a SongClips]) -> (Vec<&'a Vec<f64>>, Vec<u32>) {
    let (mut rows, mut labels) = labelled(songs.iter().copied());
    for s in songs.iter().filter(|s| !s.noisy.is_empty()) {
        let again = s.noisy.len().min(s.real.len());
        rows.extend(s.real.iter().take(again));
        labels.extend(std::iter::repeat_n(REAL, again));
        rows.extend(s.noisy.iter());
        labels.extend(std::iter::repeat_n(GENERATED, s.noisy.len()));
    }
    (rows, labels)
}

/// Trains both classifiers on `train` and calls `test`'s clips: the linear
/// classifier's calls, then the forest's.
fn train_and_call(
    train: &[&SongClips],
    test: &SongClips,
    seed: u64,
) -> Result<(Calls, Calls), DetectionError> {
    let fail = |e: smartcore::error::Failed| DetectionError::Classifier(e.to_string());
    let (rows, labels) = training(train);
    let by = standardiser(&rows);
    let x = matrix(&standardised(&rows, &by))?;
    let (mut test_rows, truth) = labelled(std::iter::once(test));
    test_rows.extend(test.noisy.iter());
    let x_test = matrix(&standardised(&test_rows, &by))?;
    let linear = LogisticRegression::fit(
        &x,
        &labels,
        LogisticRegressionParameters::default().with_alpha(1.0 / C),
    )
    .map_err(fail)?;
    let forest = RandomForestClassifier::fit(
        &x,
        &labels,
        RandomForestClassifierParameters::default()
            .with_n_trees(TREES)
            .with_seed(seed),
    )
    .map_err(fail)?;
    let count = |called: Vec<u32>| {
        let mut calls = Calls::default();
        for (t, c) in truth.iter().zip(&called) {
            calls.add(*t, *c);
        }
        let noisy = &called[truth.len()..];
        calls.noisy = noisy.len();
        calls.noisy_caught = noisy.iter().filter(|&&c| c == GENERATED).count();
        calls
    };
    Ok((
        count(linear.predict(&x_test).map_err(fail)?),
        count(forest.predict(&x_test).map_err(fail)?),
    ))
}

/// The test on `songs` (each with clips of both kinds), its forest seeded
/// `seed`: leave one song out, then the weights of a linear classifier
/// trained on them all, and the named tells.
pub fn detect(songs: &[SongClips], seed: u64) -> Result<Detection, DetectionError> {
    let usable: Vec<&SongClips> = songs
        .iter()
        .filter(|s| !s.real.is_empty() && !s.generated.is_empty())
        .collect();
    if usable.len() < 2 {
        return Err(DetectionError::TooFew(usable.len()));
    }
    let (mut linear_all, mut forest_all) = (Calls::default(), Calls::default());
    let (mut linear, mut forest) = (Told::default(), Told::default());
    for (k, test) in usable.iter().enumerate() {
        let train: Vec<&SongClips> = usable
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, s)| *s)
            .collect();
        let (l, f) = train_and_call(&train, test, seed)?;
        linear.songs.push(l.balanced_accuracy());
        forest.songs.push(f.balanced_accuracy());
        linear_all.merge(l);
        forest_all.merge(f);
    }
    linear.pooled = linear_all.balanced_accuracy();
    forest.pooled = forest_all.balanced_accuracy();
    let noise = (linear_all.noisy > 0).then(|| (linear_all.noise(), forest_all.noise()));

    let (rows, labels) = training(&usable);
    let by = standardiser(&rows);
    let x = matrix(&standardised(&rows, &by))?;
    let all = LogisticRegression::fit(
        &x,
        &labels,
        LogisticRegressionParameters::default().with_alpha(1.0 / C),
    )
    .map_err(|e| DetectionError::Classifier(e.to_string()))?;
    let coefficients = all.coefficients();
    let real: Vec<Vec<f64>> = usable.iter().flat_map(|s| s.real.clone()).collect();
    let generated: Vec<Vec<f64>> = usable.iter().flat_map(|s| s.generated.clone()).collect();
    let mean = |clips: &[Vec<f64>], j: usize| {
        clips.iter().map(|c| c[j]).sum::<f64>() / clips.len().max(1) as f64
    };
    let mut weights: Vec<Weight> = feature_names()
        .into_iter()
        .enumerate()
        .map(|(j, name)| Weight {
            name,
            weight: *coefficients.get((0, j)),
            real: mean(&real, j),
            generated: mean(&generated, j),
        })
        .collect();
    weights.sort_by(|a, b| b.weight.abs().total_cmp(&a.weight.abs()));
    weights.truncate(TOP_FEATURES);
    let tells = Tell::ALL
        .iter()
        .map(|t| TellValue {
            name: t.name.to_string(),
            real: t.of(&real),
            generated: t.of(&generated),
            within: t.within,
        })
        .collect();
    Ok(Detection {
        songs: usable.iter().map(|s| s.name.clone()).collect(),
        clips: (real.len(), generated.len()),
        linear,
        forest,
        noise,
        weights,
        tells,
    })
}

/// The control: each song's real clips dealt at random (seeded) into two
/// labelled halves, tested as real against generated. A test that tells
/// dances apart by what they are, not by which song they are of, scores
/// about 0.5 here.
pub fn random_halves(real: &[SongClips], seed: u64) -> Result<Detection, DetectionError> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let halves: Vec<SongClips> = real
        .iter()
        .map(|s| {
            let mut clips = s.real.clone();
            clips.shuffle(&mut rng);
            let generated = clips.split_off(clips.len() / 2);
            SongClips {
                name: s.name.clone(),
                real: clips,
                generated,
                noisy: Vec::new(),
            }
        })
        .collect();
    detect(&halves, seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// Clips of `songs` songs whose features are noise (uniform on -1..1),
    /// the generated ones shifted by `shift` in features 3 to 12.
    fn clips(songs: usize, shift: f64, seed: u64) -> Vec<SongClips> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let p = feature_names().len();
        let mut row = |offset: f64| -> Vec<f64> {
            (0..p)
                .map(|j| {
                    rng.random::<f64>() * 2.0 - 1.0
                        + if (3..13).contains(&j) { offset } else { 0.0 }
                })
                .collect()
        };
        (0..songs)
            .map(|k| SongClips {
                name: format!("song {k}"),
                real: (0..20).map(|_| row(0.0)).collect(),
                generated: (0..20).map(|_| row(shift)).collect(),
                noisy: (0..5).map(|_| row(shift)).collect(),
            })
            .collect()
    }

    #[test]
    fn it_tells_what_differs_and_not_what_does_not() {
        let apart = detect(&clips(4, 1.0, 1), 0).unwrap();
        assert!(apart.linear.pooled > 0.95, "{apart:?}");
        assert!(apart.forest.pooled > 0.95, "{apart:?}");
        // The "noisy" clips here look generated: called so.
        let (linear, forest) = apart.noise.unwrap();
        assert!(
            linear.noisy > 0.9 && forest.noisy > 0.9,
            "{linear:?} {forest:?}"
        );
        assert!(linear.clean < 0.1, "{linear:?}");
        let shifted = &feature_names()[3..13];
        for w in &apart.weights[..5] {
            assert!(shifted.contains(&w.name), "{w:?}");
            assert!(w.weight < 0.0, "the generated clips are higher: {w:?}");
        }
        let alike = detect(&clips(4, 0.0, 2), 0).unwrap();
        assert!((alike.pooled() - 0.5).abs() < 0.15, "{alike:?}");
        assert_eq!(alike.linear.songs.len(), 4);
    }

    #[test]
    fn the_same_clips_give_the_same_result() {
        let songs = clips(3, 0.5, 3);
        assert_eq!(detect(&songs, 7).unwrap(), detect(&songs, 7).unwrap());
        let halves = random_halves(&clips(3, 1.0, 4), 0).unwrap();
        assert!((halves.pooled() - 0.5).abs() < 0.2, "{halves:?}");
    }

    #[test]
    fn too_few_songs_is_an_error() {
        assert!(matches!(
            detect(&clips(1, 1.0, 5), 0),
            Err(DetectionError::TooFew(1))
        ));
    }
}
