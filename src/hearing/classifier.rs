//! A style classifier: multinomial logistic regression on standardised
//! features, small enough (120 rows: 40 songs at three tempos, 27 features)
//! to train on each use.
//!
//! Training minimises `½ |W|² + C Σᵢ −log p(yᵢ | xᵢ)` over the weights `W`
//! (the intercepts unpenalised), the objective of scikit-learn's
//! `LogisticRegression(C)` after its `StandardScaler`, by Nesterov's
//! accelerated gradient descent with the steps the loss's smoothness allows
//! (the intercepts' and the weights' apart), its momentum restarted
//! whenever a step runs against the gradient.
//! The problem is convex, so the answer does not depend on where it starts.

use crate::motion::Style;

/// The regularisation `C` the shipped classifier trains with: the inverse
/// of the weight penalty, small enough that 40 songs do not get memorised.
pub const C: f64 = 0.3;

/// Gradient steps of [`Classifier::train`]: enough that four times as many
/// move no probability of a shipped song by 1e-9.
pub const STEPS: usize = 1000;

/// One song to learn from: its style and its features.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    /// The style it is danced as.
    pub style: Style,
    /// Its features ([`super::rhythm::signature`]).
    pub features: Vec<f64>,
}

/// A trained classifier.
#[derive(Debug, Clone, PartialEq)]
pub struct Classifier {
    /// The styles it tells apart, in the order of its weights' rows.
    pub styles: Vec<Style>,
    /// Each feature's mean over the training songs.
    mean: Vec<f64>,
    /// One over each feature's standard deviation (1 where it is 0).
    inv_sd: Vec<f64>,
    /// Per style: the intercept, then one weight per standardised feature.
    weights: Vec<Vec<f64>>,
}

/// A style and how likely the classifier finds it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guess {
    /// The style.
    pub style: Style,
    /// Its probability, 0 to 1.
    pub probability: f64,
}

impl Classifier {
    /// Trains on `examples` (all with the same number of features) with
    /// regularisation `c`; `None` without examples.
    pub fn train(examples: &[Example], c: f64) -> Option<Classifier> {
        let first = examples.first()?;
        let dims = first.features.len();
        let mut styles: Vec<Style> = examples.iter().map(|e| e.style).collect();
        styles.sort();
        styles.dedup();
        let n = examples.len() as f64;
        let mean: Vec<f64> = (0..dims)
            .map(|j| examples.iter().map(|e| e.features[j]).sum::<f64>() / n)
            .collect();
        let inv_sd: Vec<f64> = (0..dims)
            .map(|j| {
                let var = examples
                    .iter()
                    .map(|e| (e.features[j] - mean[j]).powi(2))
                    .sum::<f64>()
                    / n;
                if var > 1e-24 { 1.0 / var.sqrt() } else { 1.0 }
            })
            .collect();
        let rows = labelled(examples, &styles, &mean, &inv_sd);
        let weights = fit(&rows, styles.len(), dims, c, STEPS);
        Some(Classifier {
            styles,
            mean,
            inv_sd,
            weights,
        })
    }

    /// How far apart two songs' features are: the root mean square of their
    /// differences in training standard deviations.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let (a, b) = (
            standardise(a, &self.mean, &self.inv_sd),
            standardise(b, &self.mean, &self.inv_sd),
        );
        let n = a.len().max(1) as f64;
        (a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt()
    }

    /// Every style's probability for a song's features, the likeliest first.
    pub fn guesses(&self, features: &[f64]) -> Vec<Guess> {
        let x = standardise(features, &self.mean, &self.inv_sd);
        let p = softmax(&self.weights, &x);
        let mut out: Vec<Guess> = self
            .styles
            .iter()
            .zip(p)
            .map(|(&style, probability)| Guess { style, probability })
            .collect();
        out.sort_by(|a, b| b.probability.total_cmp(&a.probability));
        out
    }
}

/// The examples as the fit reads them: each one's class (its style's place
/// in `styles`) and its standardised features.
fn labelled(
    examples: &[Example],
    styles: &[Style],
    mean: &[f64],
    inv_sd: &[f64],
) -> Vec<(usize, Vec<f64>)> {
    examples
        .iter()
        .map(|e| {
            let class = styles.iter().position(|&s| s == e.style).unwrap_or(0);
            (class, standardise(&e.features, mean, inv_sd))
        })
        .collect()
}

/// `x` standardised: each value minus its mean, times one over its
/// deviation; non-finite values become the mean.
fn standardise(x: &[f64], mean: &[f64], inv_sd: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(mean)
        .zip(inv_sd)
        .map(|((&v, m), s)| if v.is_finite() { (v - m) * s } else { 0.0 })
        .collect()
}

/// The class probabilities of standardised `x` under `weights` (intercept
/// first in each row).
fn softmax(weights: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    let scores: Vec<f64> = weights
        .iter()
        .map(|w| w[0] + w[1..].iter().zip(x).map(|(a, b)| a * b).sum::<f64>())
        .collect();
    let top = scores.iter().copied().fold(f64::MIN, f64::max);
    let exp: Vec<f64> = scores.iter().map(|s| (s - top).exp()).collect();
    let total: f64 = exp.iter().sum();
    exp.iter().map(|e| e / total).collect()
}

/// The weights minimising the module's objective, by accelerated gradient
/// descent from zero.
fn fit(
    rows: &[(usize, Vec<f64>)],
    classes: usize,
    dims: usize,
    c: f64,
    steps: usize,
) -> Vec<Vec<f64>> {
    let zero = vec![vec![0.0; dims + 1]; classes];
    // Without a second class, or without the data's term (C = 0), zero
    // minimises the objective.
    if classes < 2 || c <= 0.0 {
        return zero;
    }
    // The cross-entropy's Hessian is at most ½ C Σ x̃ x̃ᵀ per class (x̃ the
    // row with the intercept's 1), and the penalty adds 1 to the weights'.
    // The features are standardised, so their mean is 0 and the intercept
    // stands apart in that bound: its step is one over ½ C n, the weights'
    // one over ½ C Σ |x|² + 1 (the trace bounding the largest eigenvalue).
    // Each step then minimises a quadratic that lies above the objective,
    // and an intercept that a tiny C leaves almost flat still moves.
    let n = rows.len() as f64;
    let intercept_step = 1.0 / (0.5 * c * n);
    let weight_step = 1.0
        / (0.5
            * c
            * rows
                .iter()
                .map(|(_, x)| x.iter().map(|v| v * v).sum::<f64>())
                .sum::<f64>()
            + 1.0);
    let gradient = |w: &[Vec<f64>]| {
        let mut g: Vec<Vec<f64>> = w
            .iter()
            .map(|row| {
                let mut r = row.clone();
                r[0] = 0.0;
                r
            })
            .collect();
        for (class, x) in rows {
            let p = softmax(w, x);
            for (k, gk) in g.iter_mut().enumerate() {
                let err = c * (p[k] - f64::from(u8::from(k == *class)));
                gk[0] += err;
                for (gj, xj) in gk[1..].iter_mut().zip(x) {
                    *gj += err * xj;
                }
            }
        }
        g
    };
    let mut w = zero.clone();
    let mut previous = zero;
    // Steps since the momentum was last reset: it is, whenever the step
    // just taken runs against the gradient it was taken along (the
    // gradient restart of O'Donoghue and Candes), which keeps the descent
    // fast on a strongly convex objective without knowing how strongly.
    let mut since = 0usize;
    for _ in 0..steps {
        let momentum = since as f64 / (since as f64 + 3.0);
        let look: Vec<Vec<f64>> = w
            .iter()
            .zip(&previous)
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| x + momentum * (x - y))
                    .collect()
            })
            .collect();
        let g = gradient(&look);
        previous = w;
        w = look
            .iter()
            .zip(&g)
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .enumerate()
                    .map(|(j, (x, y))| {
                        let step = if j == 0 { intercept_step } else { weight_step };
                        x - step * y
                    })
                    .collect()
            })
            .collect();
        let against: f64 = g
            .iter()
            .zip(w.iter().zip(&previous))
            .flat_map(|(gk, (a, b))| {
                gk.iter()
                    .zip(a.iter().zip(b))
                    .map(|(g, (x, y))| g * (x - y))
            })
            .sum();
        since = if against > 0.0 { 0 } else { since + 1 };
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(style: Style, features: &[f64]) -> Example {
        Example {
            style,
            features: features.to_vec(),
        }
    }

    #[test]
    fn separable_styles_are_told_apart_and_probabilities_sum_to_one() {
        let examples = [
            example(Style::WALTZ, &[0.0, 1.0]),
            example(Style::WALTZ, &[0.2, 0.9]),
            example(Style::RUMBA, &[1.0, 0.0]),
            example(Style::RUMBA, &[0.9, 0.1]),
            example(Style::TANGO, &[1.0, 1.0]),
        ];
        let c = Classifier::train(&examples, 10.0).unwrap();
        assert_eq!(c.styles.len(), 3);
        for e in &examples {
            let g = c.guesses(&e.features);
            assert_eq!(g[0].style, e.style, "{g:?}");
            let total: f64 = g.iter().map(|g| g.probability).sum();
            assert!((total - 1.0).abs() < 1e-9);
            assert!(g.windows(2).all(|w| w[0].probability >= w[1].probability));
        }
        // A vanishing C leaves only the unpenalised intercepts: every song
        // gets the styles' shares of the examples (2, 2 and 1 of 5).
        let flat = Classifier::train(&examples, 1e-6).unwrap();
        let g = flat.guesses(&[0.0, 1.0]);
        let share = |s: Style| g.iter().find(|g| g.style == s).unwrap().probability;
        assert!((share(Style::WALTZ) - 0.4).abs() < 0.02, "{g:?}");
        assert!((share(Style::TANGO) - 0.2).abs() < 0.02, "{g:?}");
    }

    #[test]
    fn training_on_the_shipped_table_has_settled() {
        let songs = crate::hearing::songs::shipped();
        let examples: Vec<Example> = songs.iter().map(|s| s.example.clone()).collect();
        let model = Classifier::train(&examples, C).unwrap();
        let rows = labelled(&examples, &model.styles, &model.mean, &model.inv_sd);
        let dims = examples[0].features.len();
        let longer = fit(&rows, model.styles.len(), dims, C, 4 * STEPS);
        let worst = rows
            .iter()
            .flat_map(|(_, x)| {
                let (a, b) = (softmax(&model.weights, x), softmax(&longer, x));
                a.into_iter().zip(b).map(|(p, q)| (p - q).abs())
            })
            .fold(0.0, f64::max);
        println!("largest change of a probability with 4 times the steps: {worst:e}");
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn one_style_or_none_is_no_classifier_to_speak_of() {
        assert!(Classifier::train(&[], C).is_none());
        let no_data = Classifier::train(
            &[example(Style::WALTZ, &[0.0]), example(Style::RUMBA, &[1.0])],
            0.0,
        )
        .unwrap();
        assert_eq!(no_data.guesses(&[1.0])[0].probability, 0.5);
        let one = Classifier::train(&[example(Style::WALTZ, &[1.0])], C).unwrap();
        assert_eq!(one.guesses(&[5.0])[0].probability, 1.0);
        // A constant feature and a non-finite input do not break it.
        let c = Classifier::train(
            &[
                example(Style::WALTZ, &[1.0, 0.0]),
                example(Style::RUMBA, &[1.0, 1.0]),
            ],
            C,
        )
        .unwrap();
        let g = c.guesses(&[f64::NAN, 1.0]);
        assert!(g.iter().all(|g| g.probability.is_finite()), "{g:?}");
        assert_eq!(g[0].style, Style::RUMBA);
    }
}
