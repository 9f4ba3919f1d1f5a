//! What the dancer hears, between the features and the engines: how many
//! beats make a bar ([`metre`]), where the bars start ([`bars`]), and which
//! style the song is, how sure we are and why.
//!
//! A song's style comes from a classifier that learned the dataset's songs,
//! each at its own tempo and 5 % either side ([`songs`]): a multinomial logistic regression ([`classifier`]) on each
//! song's rhythm signature ([`rhythm`]), how strongly its onsets repeat at
//! each period from a sixth of a second to four seconds. It gives every
//! style a probability; the likeliest of the styles the model and library
//! offer is danced, and the summary says how likely, and which came next.
//! Where a style the classifier never learned is offered (a library of
//! one's own styles), the tempo and metre rules of [`rules`] pick.
//!
//! How well it tells the styles apart, each song classified by a model that
//! never heard it, is in docs/features.md (`dance2gltf analyze-styles`).

pub mod bars;
pub mod check;
pub mod classifier;
pub mod grid;
pub mod metre;
pub mod rhythm;
pub mod rules;
pub mod songs;

pub use classifier::Guess;

use crate::features::Analysis;
use crate::features::tempogram::WIN;
use crate::motion::Style;
use metre::MIN_BEATS;

/// A style picked for a song, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The style.
    pub style: Style,
    /// One sentence saying why, for the user.
    pub reason: String,
    /// The classifier's probability for each offered style it knows, the
    /// likeliest (the one picked) first; empty when the style was asked for
    /// or picked by the rules.
    pub guesses: Vec<Guess>,
    /// False when the classifier's probabilities say little: the music is
    /// too short, or unlike every song it learned from (the reason says
    /// which).
    pub sure: bool,
}

impl Choice {
    /// A style the user asked for.
    pub fn asked(style: Style) -> Choice {
        Choice {
            style,
            reason: format!("{}, as asked", style.name()),
            guesses: Vec::new(),
            sure: true,
        }
    }

    /// The picked style's probability, if the classifier picked it.
    pub fn confidence(&self) -> Option<f64> {
        self.guesses.first().map(|g| g.probability)
    }
}

/// Picks a style for a song among those offered, each with its beats per
/// bar: the classifier's likeliest offered style, or the rules' choice
/// ([`rules::choose_among`]) when a style it never learned is offered (it
/// cannot weigh one it does not know). `offered` must not be empty.
pub fn choose_among(analysis: &Analysis, offered: &[(Style, usize)]) -> Choice {
    let model = songs::classifier();
    if offered.iter().any(|(s, _)| !model.styles.contains(s)) {
        return rules::choose_among(analysis, offered);
    }
    let signature = rhythm::signature(&analysis.tempogram);
    let known = offered_guesses(model.guesses(&signature), offered);
    let Some(best) = known.first().copied() else {
        return rules::choose_among(analysis, offered);
    };
    let next = match known.get(1) {
        Some(g) => format!("; next {} {:.2}", g.style, g.probability),
        None => String::new(),
    };
    let caveat = caveat(analysis, &signature);
    let guess = match &caveat {
        Some(why) => format!(" (a guess: {why})"),
        None => String::new(),
    };
    Choice {
        style: best.style,
        reason: format!(
            "{} ({:.2}{next}) from the song's rhythm, as the {} songs of the dataset taught it{guess}",
            best.style,
            best.probability,
            songs::song_count(songs::shipped())
        ),
        guesses: known,
        sure: caveat.is_none(),
    }
}

/// `guesses` restricted to the offered styles, their probabilities scaled
/// to sum to 1, the likeliest first.
fn offered_guesses(guesses: Vec<Guess>, offered: &[(Style, usize)]) -> Vec<Guess> {
    let kept: Vec<Guess> = guesses
        .into_iter()
        .filter(|g| offered.iter().any(|&(s, _)| s == g.style))
        .collect();
    let total: f64 = kept.iter().map(|g| g.probability).sum();
    if total.is_nan() || total <= 0.0 {
        return Vec::new();
    }
    kept.into_iter()
        .map(|g| Guess {
            probability: g.probability / total,
            ..g
        })
        .collect()
}

/// How much farther than [`songs::familiar_within`] a song may be from the
/// nearest shipped song before its style is called a guess.
pub const FAMILIAR_MARGIN: f64 = 1.5;

/// What the reason adds when the probabilities say little: the music is
/// too short for its signature (under one tempogram window, about 15 s, or
/// [`MIN_BEATS`] beats), or its signature is unlike every song the
/// classifier learned from ([`songs::familiar_within`]).
fn caveat(analysis: &Analysis, signature: &[f64]) -> Option<String> {
    let window = WIN as f64 / crate::features::FPS;
    if analysis.duration < window || analysis.beats.len() < MIN_BEATS {
        return Some(format!(
            "only {:.1} s and {} beats of music, under the {window:.0} s and {MIN_BEATS} beats it learned from",
            analysis.duration,
            analysis.beats.len()
        ));
    }
    let nearest = songs::nearest(signature);
    let within = FAMILIAR_MARGIN * songs::familiar_within();
    (nearest > within).then(|| {
        format!(
            "its rhythm is unlike every song it learned from ({nearest:.2} from the nearest, against {within:.2})"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_offered_styles_are_guessed_and_they_sum_to_one() {
        let guesses = vec![
            Guess {
                style: Style::WALTZ,
                probability: 0.5,
            },
            Guess {
                style: Style::TANGO,
                probability: 0.3,
            },
            Guess {
                style: Style::RUMBA,
                probability: 0.2,
            },
        ];
        let kept = offered_guesses(guesses.clone(), &[(Style::RUMBA, 4), (Style::TANGO, 4)]);
        assert_eq!(kept.len(), 2);
        assert_eq!(kept[0].style, Style::TANGO);
        assert!((kept[0].probability - 0.6).abs() < 1e-12);
        let foxtrot = Style::new("foxtrot").unwrap();
        assert!(offered_guesses(guesses, &[(foxtrot, 4)]).is_empty());
    }
}
