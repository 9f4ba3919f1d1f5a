//! What the dancer hears, between the features and the engines: how long a
//! bar is and how many beats make it ([`metre`]), which beats are counted
//! ([`count`], the one owner of the beat), where the bars start ([`bars`]),
//! and which style the song is, how sure we are and why.
//!
//! The metre comes first, from the music alone; the style is then chosen
//! among the styles of that metre, weighted by how sure the metre is
//! ([`metre_weighted`]). Within a metre, a song's style comes from a classifier that learned the dataset's songs,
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
pub mod count;
pub mod metre;
pub mod rhythm;
pub mod rules;
pub mod songs;

pub use classifier::Guess;

use crate::features::Analysis;
use crate::features::tempogram::WIN;
use crate::motion::Style;
use bars::MIN_BEATS;
use metre::Metre;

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
/// bar: the likeliest offered style, the classifier's probabilities
/// weighted by the metre heard ([`metre_weighted`]), or the rules' choice
/// ([`rules::choose_among`]) when a style the classifier never learned is
/// offered (it cannot weigh one it does not know). `offered` must not be
/// empty.
pub fn choose_among(
    analysis: &Analysis,
    heard: Option<Metre>,
    offered: &[(Style, usize)],
) -> Choice {
    let model = songs::classifier();
    let by_rules = || rules::choose_among(&count::count(analysis, heard, None), offered);
    if offered.iter().any(|(s, _)| !model.styles.contains(s)) {
        return by_rules();
    }
    let signature = rhythm::signature(&analysis.tempogram);
    let known = metre_weighted(model.guesses(&signature), offered, heard);
    let Some(best) = known.first().copied() else {
        return by_rules();
    };
    let next = match known.get(1) {
        Some(g) => format!("; next {} {:.2}", g.style, g.probability),
        None => String::new(),
    };
    let caveat = caveat(analysis, heard, &signature);
    let guess = match &caveat {
        Some(why) => format!(" (a guess: {why})"),
        None => String::new(),
    };
    Choice {
        style: best.style,
        reason: format!(
            "{} ({:.2}{next}) from the song's {} and its rhythm, as the {} songs of the dataset taught it{guess}",
            best.style,
            best.probability,
            metre::describe(heard),
            songs::song_count(songs::shipped())
        ),
        guesses: known,
        sure: caveat.is_none(),
    }
}

/// The classifier's `guesses` restricted to the offered styles and
/// weighted by the metre heard, the likeliest first. The metre's
/// probability is taken as `(1 + confidence) / 2`; the offered styles of the
/// heard metre share it, the others the rest, each group in proportion to
/// the classifier's probabilities within it (a group none of whose styles
/// is offered gives its share to the other). Without a metre, the
/// classifier's probabilities scaled to sum to 1.
pub fn metre_weighted(
    guesses: Vec<Guess>,
    offered: &[(Style, usize)],
    metre: Option<Metre>,
) -> Vec<Guess> {
    let kept: Vec<(Guess, usize)> = guesses
        .into_iter()
        .filter_map(|g| {
            offered
                .iter()
                .find(|&&(s, _)| s == g.style)
                .map(|&(_, per_bar)| (g, per_bar))
        })
        .collect();
    let in_metre = |per_bar: usize| metre.is_none_or(|m| m.beats_per_bar() == per_bar);
    let total = |inside: bool| -> f64 {
        kept.iter()
            .filter(|(_, b)| in_metre(*b) == inside)
            .map(|(g, _)| g.probability)
            .sum()
    };
    let (mass_in, mass_out) = (total(true), total(false));
    let heard = metre.map_or(1.0, |m| (1.0 + m.confidence) / 2.0);
    let (share_in, share_out) = match (mass_in > 0.0, mass_out > 0.0) {
        (true, true) => (heard, 1.0 - heard),
        (true, false) => (1.0, 0.0),
        (false, true) => (0.0, 1.0),
        (false, false) => return Vec::new(),
    };
    let mut out: Vec<Guess> = kept
        .into_iter()
        .map(|(g, b)| {
            let (share, mass) = if in_metre(b) {
                (share_in, mass_in)
            } else {
                (share_out, mass_out)
            };
            Guess {
                probability: share * g.probability / mass,
                ..g
            }
        })
        .filter(|g| g.probability.is_finite())
        .collect();
    out.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    out
}

/// How much farther than [`songs::familiar_within`] a song may be from the
/// nearest shipped song before its style is called a guess.
pub const FAMILIAR_MARGIN: f64 = 1.5;

/// What the reason adds when the probabilities say little: the music is
/// too short for its signature (under one tempogram window, about 15 s, or
/// [`MIN_BEATS`] beats), its metre is unsure ([`metre::SURE`]), or its
/// signature is unlike every song the classifier learned from
/// ([`songs::familiar_within`]).
fn caveat(analysis: &Analysis, heard: Option<Metre>, signature: &[f64]) -> Option<String> {
    let window = WIN as f64 / crate::features::FPS;
    if analysis.duration < window || analysis.beats.len() < MIN_BEATS {
        return Some(format!(
            "only {:.1} s and {} beats of music, under the {window:.0} s and {MIN_BEATS} beats it learned from",
            analysis.duration,
            analysis.beats.len()
        ));
    }
    if !heard.is_some_and(|m| m.sure()) {
        return Some(format!("the metre is unsure ({})", metre::describe(heard)));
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
    fn only_offered_styles_are_guessed_and_the_metre_weighs_them() {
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
        let kept = metre_weighted(
            guesses.clone(),
            &[(Style::RUMBA, 4), (Style::TANGO, 4)],
            None,
        );
        assert_eq!(kept.len(), 2);
        assert_eq!(kept[0].style, Style::TANGO);
        assert!((kept[0].probability - 0.6).abs() < 1e-12);
        let foxtrot = Style::new("foxtrot").unwrap();
        assert!(metre_weighted(guesses.clone(), &[(foxtrot, 4)], None).is_empty());
        // A sure duple metre outweighs the classifier's waltz.
        let duple = Metre {
            kind: metre::Kind::Duple,
            bar: 60.0,
            confidence: 0.8,
            triple: 0.0,
            duple: 3.0,
            quintuple: 0.0,
            recurs: 5.0,
        };
        let four = [(Style::WALTZ, 3), (Style::TANGO, 4), (Style::RUMBA, 4)];
        let w = metre_weighted(guesses.clone(), &four, Some(duple));
        assert_eq!(w[0].style, Style::TANGO);
        assert!((w[0].probability - 0.9 * 0.6).abs() < 1e-12, "{w:?}");
        assert!((w[2].probability - 0.1).abs() < 1e-12, "{w:?}");
        let sum: f64 = w.iter().map(|g| g.probability).sum();
        assert!((sum - 1.0).abs() < 1e-12);
        // With no offered style of the heard metre, the others share all.
        let w = metre_weighted(guesses, &[(Style::WALTZ, 3)], Some(duple));
        assert_eq!((w[0].style, w[0].probability), (Style::WALTZ, 1.0));
    }
}
