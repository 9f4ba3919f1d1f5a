//! Choosing a dance style for a song from its tempo and metre.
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
//! [`HALVE_ABOVE`] are halved first (a 167 BPM waltz is an 84 BPM waltz
//! counted in eighths).

use crate::features::Analysis;
use crate::features::bars::HALVE_ABOVE;
use crate::features::metre::{Metre, metre};
use crate::motion::Style;

/// Duple-metre songs slower than this (BPM) dance a rumba (25-27 bars a
/// minute in 4/4 is 100-108 BPM; the dataset's rumbas sit at 88-125).
pub const RUMBA_BELOW: f64 = 110.0;

/// Duple-metre songs from this tempo (BPM) up dance a tango (31-33 bars a
/// minute in 4/4, against the cha-cha's 30-32).
pub const TANGO_FROM: f64 = 128.0;

/// A style picked for a song, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The style.
    pub style: Style,
    /// One sentence saying why, for the user.
    pub reason: String,
}

/// Picks a style for a song from its tempo and metre (see the module's
/// table).
pub fn choose(analysis: &Analysis) -> Choice {
    let estimate = metre(&analysis.onset, &analysis.beats);
    choose_from(analysis.tempo, estimate)
}

/// [`choose`] for a tempo (BPM, 0 if unknown) and a metre estimate.
pub fn choose_from(tempo: f64, estimate: Option<Metre>) -> Choice {
    let beat = if tempo > HALVE_ABOVE {
        tempo / 2.0
    } else {
        tempo
    };
    let metre_text = match estimate {
        Some(m) => format!(
            "{} beats a bar (accent contrast {:.2} in threes and sixes, {:.2} in fours and eights)",
            m.beats_per_bar, m.triple, m.duple
        ),
        None => "too few beats to tell the metre, taken as 4 a bar".to_string(),
    };
    let triple = estimate.is_some_and(|m| m.beats_per_bar == 3);
    let (style, rule) = if triple {
        (Style::Waltz, "a triple metre".to_string())
    } else if beat < RUMBA_BELOW {
        (Style::Rumba, format!("duple and below {RUMBA_BELOW} BPM"))
    } else if beat < TANGO_FROM {
        (
            Style::ChaCha,
            format!("duple and {RUMBA_BELOW} to {TANGO_FROM} BPM"),
        )
    } else {
        (Style::Tango, format!("duple and {TANGO_FROM} BPM or more"))
    };
    let halved = if beat != tempo {
        format!(" (counted as {beat:.1})")
    } else {
        String::new()
    };
    Choice {
        style,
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
        assert_eq!(choose_from(88.0, metre_of(3)).style, Style::Waltz);
        assert_eq!(choose_from(167.0, metre_of(3)).style, Style::Waltz);
        assert_eq!(choose_from(100.0, metre_of(4)).style, Style::Rumba);
        assert_eq!(choose_from(122.0, metre_of(4)).style, Style::ChaCha);
        assert_eq!(choose_from(130.0, metre_of(4)).style, Style::Tango);
        assert_eq!(choose_from(0.0, None).style, Style::Rumba);
        // Double time is halved: 200 BPM counted in eighths is a 100 BPM rumba.
        let c = choose_from(200.0, metre_of(4));
        assert_eq!(c.style, Style::Rumba);
        assert!(c.reason.contains("counted as 100.0"), "{}", c.reason);
    }
}
