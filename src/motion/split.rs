//! The one training/validation split of the dataset, by sequence.
//!
//! 85% of the sequences train and 15% validate, stratified by style: of each
//! style's `n` sequences, ordered by number, `round(0.15 n)` validate, taken
//! from the middle of `k` equal parts of that order ([`stratified`]). That
//! gives 4 of the 29 waltzes, 1 of the 6 rumbas, 1 of the 4 cha-chas and none
//! of the tangos: the dataset has a single tango sequence, and it trains.
//! The result is fixed in [`VALIDATION`] so that every user of the data (and
//! a dataset folder missing some sequences) sees the same split. The
//! sequences of a folder of one's own (`dance2gltf import-capture`) are not
//! in it: they all train.
//!
//! The sequences of a style share material: 94% of the sampled waltz
//! validation frames have a training frame within 0.1 cm rms per joint (13%
//! for cha-cha, 12% for rumba), so waltz validation says little about
//! generalisation; the tests measure this.

use super::dataset::parse_name;
use super::style::Style;

/// Share of each style's sequences that validate.
pub const VALIDATION_SHARE: f64 = 0.15;

/// The validation sequences: `DANCE_W_6`, `DANCE_W_15`, `DANCE_W_24`,
/// `DANCE_W_31`, `DANCE_C_6` and `DANCE_R_5`. Every other sequence trains.
pub const VALIDATION: [&str; 6] = [
    "DANCE_W_6",
    "DANCE_W_15",
    "DANCE_W_24",
    "DANCE_W_31",
    "DANCE_C_6",
    "DANCE_R_5",
];

/// The two parts of the split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// Sequences the model learns from (and the statistics come from).
    Train,
    /// Sequences held out to measure the model.
    Validation,
}

impl Part {
    /// The part a sequence belongs to.
    pub fn of(name: &str) -> Part {
        if VALIDATION.contains(&name) {
            Part::Validation
        } else {
            Part::Train
        }
    }
}

/// The rule [`VALIDATION`] was made with: for each style, `round(share · n)`
/// of its `n` sequences among `names`, ordered by number, the `i`-th taken at
/// position `floor((i + 1/2) · n / k)`. Names that are not sequence names are
/// left out.
pub fn stratified(names: &[String], share: f64) -> Vec<String> {
    let mut picked = Vec::new();
    for style in Style::DATASET {
        let mut own: Vec<(u32, &String)> = names
            .iter()
            .filter_map(|n| match parse_name(n) {
                Some((s, num)) if s == style => Some((num, n)),
                _ => None,
            })
            .collect();
        own.sort();
        let n = own.len();
        let k = (share * n as f64).round() as usize;
        for i in 0..k {
            let at = ((i as f64 + 0.5) * n as f64 / k as f64) as usize;
            picked.push(own[at].1.clone());
        }
    }
    picked
}
