//! Dance styles: named by the data. The paper's dataset has four (waltz,
//! tango, cha-cha and rumba, one letter each in its folder names); a studio's
//! own capture brings any others (`docs/capture.md`), and a model or unit
//! library offers the styles it was made from.

use std::cmp::Ordering;
use std::fmt;
use std::sync::Mutex;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Longest style name, in characters.
pub const MAX_NAME: usize = 32;

/// A dance style: its name, lowercase letters, digits and `-`, starting with
/// a letter.
///
/// Cheap to copy: a name is kept once for the life of the program (a
/// program meets a handful of styles). The dataset's four come first in
/// [`Style::DATASET`]'s order, then any others by name.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Style(&'static str);

/// A name that cannot be a style.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{0:?} is not a style name (lowercase letters, digits and '-', starting with a letter, at most {MAX_NAME} characters)"
)]
pub struct StyleNameError(pub String);

/// What ballroom teaches of a style: the beats in its bar and its
/// competition tempo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facts {
    /// Beats in a bar of its music.
    pub beats_per_bar: usize,
    /// The WDSF's competition tempo, bars a minute (lowest, highest).
    pub bars_per_minute: (f64, f64),
}

/// The dataset's styles' facts: the one table every stage reads.
pub const FACTS: [(Style, Facts); 4] = [
    (Style::WALTZ, Facts::of(3, 28.0, 30.0)),
    (Style::TANGO, Facts::of(4, 31.0, 33.0)),
    (Style::CHA_CHA, Facts::of(4, 30.0, 32.0)),
    (Style::RUMBA, Facts::of(4, 25.0, 27.0)),
];

impl Facts {
    /// Facts of `beats_per_bar` beats a bar, danced at `lo` to `hi` bars a
    /// minute.
    const fn of(beats_per_bar: usize, lo: f64, hi: f64) -> Facts {
        Facts {
            beats_per_bar,
            bars_per_minute: (lo, hi),
        }
    }
}

/// How far outside the competition tempo a song may be played and still be
/// the style's (a fraction of the range's ends): dance music is played a
/// little off the competition tempos (the dataset's rumbas at 88-107 BPM).
pub const SLACK: f64 = 0.15;

/// Names of the styles met so far beyond the dataset's four.
static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());

impl Style {
    /// Waltz, sequences `DANCE_W_*`.
    pub const WALTZ: Style = Style("waltz");
    /// Tango, sequences `DANCE_T_*`.
    pub const TANGO: Style = Style("tango");
    /// Cha-cha, sequences `DANCE_C_*`.
    pub const CHA_CHA: Style = Style("cha-cha");
    /// Rumba, sequences `DANCE_R_*`.
    pub const RUMBA: Style = Style("rumba");

    /// The paper's dataset's four styles, in a fixed order.
    pub const DATASET: [Style; 4] = [Style::WALTZ, Style::TANGO, Style::CHA_CHA, Style::RUMBA];

    /// The style called `name` (any case; stored lowercase).
    pub fn new(name: &str) -> Result<Style, StyleNameError> {
        let lower = name.to_ascii_lowercase();
        let valid = lower.len() <= MAX_NAME
            && lower.starts_with(|c: char| c.is_ascii_lowercase())
            && lower
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if !valid {
            return Err(StyleNameError(name.to_string()));
        }
        if let Some(style) = Style::DATASET.into_iter().find(|s| s.0 == lower) {
            return Ok(style);
        }
        let mut names = NAMES
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let name = match names.iter().find(|n| **n == lower) {
            Some(&known) => known,
            None => {
                let kept: &'static str = Box::leak(lower.into_boxed_str());
                names.push(kept);
                kept
            }
        };
        Ok(Style(name))
    }

    /// The style's name, like "waltz" or "cha-cha".
    pub fn name(self) -> &'static str {
        self.0
    }

    /// The letter standing for one of the dataset's styles in its folder
    /// names (W, T, C, R); other styles have none.
    pub fn letter(self) -> Option<char> {
        let letters = ['W', 'T', 'C', 'R'];
        Style::DATASET
            .iter()
            .position(|&s| s == self)
            .map(|i| letters[i])
    }

    /// The dataset's style with this letter (W, T, C or R, any case).
    pub fn from_letter(letter: char) -> Option<Style> {
        Style::DATASET
            .into_iter()
            .find(|s| s.letter() == Some(letter.to_ascii_uppercase()))
    }

    /// What [`FACTS`] says of the style, if it is one of the dataset's.
    pub fn facts(self) -> Option<Facts> {
        FACTS.iter().find(|(s, _)| *s == self).map(|&(_, f)| f)
    }

    /// Beats in a bar of the style's music when its data does not say: its
    /// [`FACTS`] (3 for a waltz), else 4.
    pub fn default_beats_per_bar(self) -> usize {
        self.facts().map_or(4, |f| f.beats_per_bar)
    }

    /// The beats a minute a dancer of the style counts, its competition
    /// tempo widened by [`SLACK`]; `None` for a style of one's own.
    pub fn beat_range(self) -> Option<(f64, f64)> {
        let f = self.facts()?;
        let (lo, hi) = f.bars_per_minute;
        let per_bar = f.beats_per_bar as f64;
        Some((lo * per_bar * (1.0 - SLACK), hi * per_bar * (1.0 + SLACK)))
    }

    /// Where the style sorts: the dataset's four first.
    fn rank(self) -> usize {
        Style::DATASET
            .iter()
            .position(|&s| s == self)
            .unwrap_or(Style::DATASET.len())
    }
}

impl Ord for Style {
    fn cmp(&self, other: &Style) -> Ordering {
        (self.rank(), self.0).cmp(&(other.rank(), other.0))
    }
}

impl PartialOrd for Style {
    fn partial_cmp(&self, other: &Style) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Style {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

impl fmt::Debug for Style {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Style({:?})", self.0)
    }
}

impl std::str::FromStr for Style {
    type Err = StyleNameError;

    fn from_str(name: &str) -> Result<Style, StyleNameError> {
        Style::new(name)
    }
}

impl Serialize for Style {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.0)
    }
}

impl<'de> Deserialize<'de> for Style {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Style, D::Error> {
        let name = String::deserialize(deserializer)?;
        Style::new(&name).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_letters_and_order() {
        assert_eq!(Style::new("Cha-Cha"), Ok(Style::CHA_CHA));
        assert_eq!(Style::from_letter('t'), Some(Style::TANGO));
        assert_eq!(Style::from_letter('X'), None);
        let foxtrot = Style::new("foxtrot").unwrap();
        assert_eq!(foxtrot, Style::new("FOXTROT").unwrap());
        assert_eq!(foxtrot.letter(), None);
        assert_eq!(foxtrot.default_beats_per_bar(), 4);
        assert_eq!(Style::WALTZ.default_beats_per_bar(), 3);
        let (lo, hi) = Style::WALTZ.beat_range().unwrap();
        assert!((lo - 71.4).abs() < 1e-9 && (hi - 103.5).abs() < 1e-9);
        let (lo, hi) = Style::RUMBA.beat_range().unwrap();
        assert!(lo < 88.0 && hi > 108.0);
        assert!(foxtrot.beat_range().is_none());
        assert!(Style::DATASET.iter().all(|s| s.facts().is_some()));
        let mut styles = [
            foxtrot,
            Style::RUMBA,
            Style::new("bolero").unwrap(),
            Style::WALTZ,
        ];
        styles.sort();
        let names: Vec<&str> = styles.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["waltz", "rumba", "bolero", "foxtrot"]);
        for bad in ["", "9lives", "two words", "é", &"x".repeat(MAX_NAME + 1)] {
            assert!(Style::new(bad).is_err(), "{bad:?}");
        }
        let json = serde_json::to_string(&foxtrot).unwrap();
        assert_eq!(json, "\"foxtrot\"");
        assert_eq!(serde_json::from_str::<Style>(&json).unwrap(), foxtrot);
        assert!(serde_json::from_str::<Style>("\"no way\"").is_err());
    }
}
