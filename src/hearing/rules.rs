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
//! A beat tracker can lock onto half or double the beat rate; tempos above
//! [`super::bars::HALVE_ABOVE`] are halved first (a 167 BPM waltz is an 84
//! BPM waltz counted in eighths).

use super::Choice;
use super::bars::counted_tempo;
use super::metre::{Metre, metre};
use crate::features::Analysis;
use crate::motion::Style;

/// Duple-metre songs slower than this (BPM) dance a rumba (25-27 bars a
/// minute in 4/4 is 100-108 BPM; the dataset's rumbas sit at 88-125).
pub const RUMBA_BELOW: f64 = 110.0;

/// Duple-metre songs from this tempo (BPM) up dance a tango (31-33 bars a
/// minute in 4/4, against the cha-cha's 30-32).
pub const TANGO_FROM: f64 = 128.0;

/// Picks a style for a song from its tempo and metre (see the module's
/// table).
pub fn choose(analysis: &Analysis) -> Choice {
    let estimate = metre(&analysis.onset, &analysis.beats);
    choose_from(analysis.tempo, estimate)
}

/// Picks a style for a song among those offered, each with its beats per
/// bar (a model and library of one's own may offer others than the
/// dataset's four): the table's style when offered, else the first offered
/// style with as many beats to the bar as the song, else the first offered.
/// `offered` must not be empty.
pub fn choose_among(analysis: &Analysis, offered: &[(Style, usize)]) -> Choice {
    let estimate = metre(&analysis.onset, &analysis.beats);
    choose_offered(choose_from(analysis.tempo, estimate), estimate, offered)
}

/// [`choose_among`] given the table's choice and the metre estimate.
fn choose_offered(rule: Choice, estimate: Option<Metre>, offered: &[(Style, usize)]) -> Choice {
    if offered.iter().any(|&(s, _)| s == rule.style) || offered.is_empty() {
        return rule;
    }
    let per_bar = estimate.map_or(4, |m| m.beats_per_bar);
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
        sure: estimate.is_some(),
        reason: format!(
            "{style} ({why}): the table would pick {}, which the model and library do not offer (they offer {})",
            rule.style,
            names.join(", ")
        ),
    }
}

/// [`choose`] for a tempo (BPM, 0 if unknown) and a metre estimate.
pub fn choose_from(tempo: f64, estimate: Option<Metre>) -> Choice {
    let beat = counted_tempo(tempo);
    let metre_text = match estimate {
        Some(m) => format!(
            "{} beats a bar (accent contrast {:.2} in threes and sixes, {:.2} in fours and eights)",
            m.beats_per_bar, m.triple, m.duple
        ),
        None => "too few beats to tell the metre, taken as 4 a bar".to_string(),
    };
    let triple = estimate.is_some_and(|m| m.beats_per_bar == 3);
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
    let halved = if beat != tempo {
        format!(" (counted as {beat:.1})")
    } else {
        String::new()
    };
    Choice {
        style,
        guesses: Vec::new(),
        sure: estimate.is_some(),
        reason: format!(
            "{} for {rule}: tempo {tempo:.1} BPM{halved}, {metre_text}",
            style.name()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metre_of(beats_per_bar: usize) -> Option<Metre> {
        Some(Metre {
            beats_per_bar,
            triple: 1.0,
            duple: 0.5,
        })
    }

    #[test]
    fn the_table_of_rules() {
        assert_eq!(choose_from(88.0, metre_of(3)).style, Style::WALTZ);
        assert_eq!(choose_from(167.0, metre_of(3)).style, Style::WALTZ);
        assert_eq!(choose_from(100.0, metre_of(4)).style, Style::RUMBA);
        assert_eq!(choose_from(122.0, metre_of(4)).style, Style::CHA_CHA);
        assert_eq!(choose_from(130.0, metre_of(4)).style, Style::TANGO);
        assert_eq!(choose_from(0.0, None).style, Style::RUMBA);
        // Double time is halved: 200 BPM counted in eighths is a 100 BPM rumba.
        let c = choose_from(200.0, metre_of(4));
        assert_eq!(c.style, Style::RUMBA);
        assert!(c.reason.contains("counted as 100.0"), "{}", c.reason);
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
