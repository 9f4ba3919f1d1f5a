//! Choosing a dance style for a song from its tempo and metre, by rules:
//! what [`super::choose_among`] falls back on when the classifier knows
//! none of the styles offered, and what it is measured against.
//!
//! The rules follow the tempos ballroom music is played at (bars per minute
//! times beats per bar) and the dataset's own songs (`docs/dataset.md`):
//!
//! | metre | tempo (BPM) | style |
//! |---|---|---|
//! | triple (3 beats a bar) | any | waltz |
//! | duple | below [`RUMBA_BELOW`] | rumba |
//! | duple | from [`RUMBA_BELOW`] to [`TANGO_FROM`] | cha-cha |
//! | duple | from [`TANGO_FROM`] | tango |
//!
//! The tempo is the counted one ([`super::count`]): a 167 BPM waltz is an 84
//! BPM waltz counted in eighths.

use super::Choice;
use super::count::Count;
use super::metre::Metre;
use crate::motion::Style;

/// Duple-metre songs slower than this (BPM) dance a rumba (25-27 bars a
/// minute in 4/4 is 100-108 BPM; the dataset's rumbas sit at 88-125).
pub const RUMBA_BELOW: f64 = 110.0;

/// Duple-metre songs from this tempo (BPM) up dance a tango (31-33 bars a
/// minute in 4/4, against the cha-cha's 30-32).
pub const TANGO_FROM: f64 = 128.0;

/// Picks a style for a song from its tempo and metre (see the module's
/// table).
pub fn choose(count: &Count) -> Choice {
    choose_from(count.tempo, count.metre)
}

/// Picks a style for a song among those offered, each with its beats per
/// bar (a model and library of one's own may offer others than the
/// dataset's four): the table's style when offered, else the first offered
/// style with as many beats to the bar as the song, else the first offered.
/// `offered` must not be empty.
pub fn choose_among(count: &Count, offered: &[(Style, usize)]) -> Choice {
    choose_offered(choose_from(count.tempo, count.metre), count.metre, offered)
}

/// [`choose_among`] given the table's choice and the metre estimate.
fn choose_offered(rule: Choice, estimate: Option<Metre>, offered: &[(Style, usize)]) -> Choice {
    if offered.iter().any(|&(s, _)| s == rule.style) || offered.is_empty() {
        return rule;
    }
    let per_bar = estimate.map_or(4, |m| m.beats_per_bar());
    let (style, metre_fits) = offered
        .iter()
        .find(|&&(_, beats)| beats == per_bar)
        .map_or((offered[0].0, false), |&(s, _)| (s, true));
    let names: Vec<&str> = offered.iter().map(|(s, _)| s.name()).collect();
    let why = if metre_fits {
        format!("its {per_bar} beats a bar")
    } else {
        "no offered style has the song's metre".to_string()
    };
    Choice {
        style,
        guesses: Vec::new(),
        sure: estimate.is_some_and(|m| m.sure()),
        reason: format!(
            "{style} ({why}): the table would pick {}, which the model and library do not offer (they offer {})",
            rule.style,
            names.join(", ")
        ),
    }
}

/// [`choose`] for a counted tempo (BPM, 0 if unknown) and a metre estimate.
pub fn choose_from(beat: f64, estimate: Option<Metre>) -> Choice {
    let metre_text = super::metre::describe(estimate);
    let triple = estimate.is_some_and(|m| m.beats_per_bar() == 3);
    let (style, rule) = if triple {
        (Style::WALTZ, "a triple metre".to_string())
    } else if beat < RUMBA_BELOW {
        (Style::RUMBA, format!("duple and below {RUMBA_BELOW} BPM"))
    } else if beat < TANGO_FROM {
        (
            Style::CHA_CHA,
            format!("duple and {RUMBA_BELOW} to {TANGO_FROM} BPM"),
        )
    } else {
        (Style::TANGO, format!("duple and {TANGO_FROM} BPM or more"))
    };
    Choice {
        style,
        guesses: Vec::new(),
        sure: estimate.is_some_and(|m| m.sure()),
        reason: format!(
            "{} for {rule}: counted at {beat:.1} BPM, {metre_text}",
            style.name()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metre_of(beats_per_bar: usize) -> Option<Metre> {
        use super::super::metre::Kind;
        Some(Metre {
            kind: if beats_per_bar == 3 {
                Kind::Triple
            } else {
                Kind::Duple
            },
            bar: 50.0,
            confidence: 0.9,
            triple: 1.0,
            duple: 0.5,
            quintuple: 0.0,
            recurs: 5.0,
        })
    }

    #[test]
    fn the_table_of_rules() {
        assert_eq!(choose_from(88.0, metre_of(3)).style, Style::WALTZ);
        assert_eq!(choose_from(167.0, metre_of(3)).style, Style::WALTZ);
        assert!(choose_from(88.0, metre_of(3)).sure);
        assert!(!choose_from(88.0, None).sure);
        assert_eq!(choose_from(100.0, metre_of(4)).style, Style::RUMBA);
        assert_eq!(choose_from(122.0, metre_of(4)).style, Style::CHA_CHA);
        assert_eq!(choose_from(130.0, metre_of(4)).style, Style::TANGO);
        assert_eq!(choose_from(0.0, None).style, Style::RUMBA);
        let c = choose_from(100.0, metre_of(4));
        assert!(c.reason.contains("counted at 100.0"), "{}", c.reason);
    }

    #[test]
    fn only_offered_styles_are_picked() {
        let foxtrot = Style::new("foxtrot").unwrap();
        let slow = Style::new("slow-waltz").unwrap();
        let offered = [(foxtrot, 4), (slow, 3)];
        let waltz = choose_from(88.0, metre_of(3));
        let c = choose_offered(waltz.clone(), metre_of(3), &offered);
        assert_eq!(c.style, slow);
        assert!(
            c.reason.contains("offer foxtrot, slow-waltz"),
            "{}",
            c.reason
        );
        let rumba = choose_from(100.0, metre_of(4));
        assert_eq!(choose_offered(rumba, metre_of(4), &offered).style, foxtrot);
        let c = choose_offered(waltz.clone(), metre_of(3), &offered[..1]);
        assert_eq!(c.style, foxtrot);
        assert!(c.reason.contains("no offered style"), "{}", c.reason);
        let own = [(Style::WALTZ, 3), (foxtrot, 4)];
        assert_eq!(choose_offered(waltz.clone(), metre_of(3), &own), waltz);
    }
}
