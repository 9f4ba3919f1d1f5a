//! The songs the style classifier learns from: a table of each song's name,
//! style and rhythm signature, shipped in `assets/styles/songs.csv` (made by
//! `dance2gltf analyze-styles --write`), and the leave-one-song-out check
//! of how well the styles are told apart.
//!
//! Each song is in the table at its own tempo and at the tempos of
//! [`PLAYED_AT`], its signature read as if it were played that much slower
//! or faster ([`super::rhythm::played_at`]). The dataset's recordings sit
//! close together (28 of its 29 waltzes at 83 to 89 BPM), and a
//! classifier that learned each style at one tempo takes the same style
//! played a little off it for another.

use std::sync::OnceLock;

use super::classifier::{C, Classifier, Example, Guess};
use super::rhythm::{played_at, signature_of_mean};
use crate::motion::Style;

/// The tempos each song is learned at, as multiples of its own: 5 % slower,
/// its own and 5 % faster.
pub const PLAYED_AT: [f64; 3] = [0.95, 1.0, 1.05];

/// The shipped table: the dataset's songs.
static SHIPPED: &str = include_str!("../../assets/styles/songs.csv");

/// One row of the table: a song at one tempo.
#[derive(Debug, Clone, PartialEq)]
pub struct Song {
    /// Its name (the dataset's sequence name).
    pub name: String,
    /// The tempo its signature is read at, a multiple of the recording's.
    pub played_at: f64,
    /// Its style and rhythm signature at that tempo.
    pub example: Example,
}

/// The table's rows for one song of `style` whose mean tempogram
/// ([`super::rhythm::mean_tempogram`]) is `mean`: one at each tempo of
/// [`PLAYED_AT`].
pub fn rows(name: &str, style: Style, mean: &[f64]) -> Vec<Song> {
    PLAYED_AT
        .iter()
        .map(|&rate| Song {
            name: name.to_string(),
            played_at: rate,
            example: Example {
                style,
                features: signature_of_mean(&played_at(mean, rate)),
            },
        })
        .collect()
}

/// Why a table could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// Not CSV, or a row is short.
    #[error("the style table is not CSV with name, style, played_at and signature columns: {0}")]
    Csv(#[from] csv::Error),
    /// A style name is not one.
    #[error("the style table's row {row} names the style {name:?}, which is not a style name")]
    Style {
        /// Row number, 1 for the first song.
        row: usize,
        /// The name.
        name: String,
    },
    /// The tempo a row is played at is not a positive number.
    #[error("the style table's row {row} has no tempo it is played at (a positive number)")]
    PlayedAt {
        /// Row number.
        row: usize,
    },
    /// A signature value is not a finite number, or a row's length differs.
    #[error("the style table's row {row} has a signature that is not {len} finite numbers")]
    Signature {
        /// Row number.
        row: usize,
        /// The signature length expected.
        len: usize,
    },
}

/// Reads a table (a header, then `name,style,played_at,v1,...,vN` per row).
pub fn read(text: &str) -> Result<Vec<Song>, TableError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let len = super::rhythm::len();
    let mut songs = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record?;
        let row = i + 1;
        let name = record.get(0).unwrap_or_default().to_string();
        let style_name = record.get(1).unwrap_or_default();
        let style = Style::new(style_name).map_err(|_| TableError::Style {
            row,
            name: style_name.to_string(),
        })?;
        let played_at = record
            .get(2)
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v > 0.0)
            .ok_or(TableError::PlayedAt { row })?;
        let features: Vec<f64> = record
            .iter()
            .skip(3)
            .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .filter(|f: &Vec<f64>| f.len() == len)
            .ok_or(TableError::Signature { row, len })?;
        songs.push(Song {
            name,
            played_at,
            example: Example { style, features },
        });
    }
    Ok(songs)
}

/// Writes a table that [`read`] reads back.
pub fn write(songs: &[Song]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "name".to_string(),
        "style".to_string(),
        "played_at".to_string(),
    ];
    let edges = super::rhythm::edges();
    header.extend(edges.windows(2).map(|b| format!("lags_{}_{}", b[0], b[1])));
    writer.write_record(&header)?;
    for song in songs {
        let mut row = vec![
            song.name.clone(),
            song.example.style.name().to_string(),
            song.played_at.to_string(),
        ];
        row.extend(song.example.features.iter().map(|v| format!("{v:.9}")));
        writer.write_record(&row)?;
    }
    writer
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))
}

/// The shipped table's songs.
pub fn shipped() -> &'static [Song] {
    static SONGS: OnceLock<Vec<Song>> = OnceLock::new();
    // The table is part of the binary and a unit test reads it.
    SONGS.get_or_init(|| read(SHIPPED).expect("assets/styles/songs.csv is a style table"))
}

/// The classifier trained on the shipped table.
pub fn classifier() -> &'static Classifier {
    static MODEL: OnceLock<Classifier> = OnceLock::new();
    MODEL.get_or_init(|| train(shipped()).expect("the shipped style table has songs"))
}

/// How far a song's features are from the nearest shipped song
/// ([`Classifier::distance`]).
pub fn nearest(features: &[f64]) -> f64 {
    let model = classifier();
    shipped()
        .iter()
        .map(|s| model.distance(features, &s.example.features))
        .fold(f64::INFINITY, f64::min)
}

/// How many songs a table holds (its rows are the songs at several tempos).
pub fn song_count(songs: &[Song]) -> usize {
    names(songs).len()
}

/// The table's song names, each once, in the order they first appear.
fn names(songs: &[Song]) -> Vec<&str> {
    let mut names: Vec<&str> = Vec::new();
    for s in songs {
        if !names.contains(&s.name.as_str()) {
            names.push(&s.name);
        }
    }
    names
}

/// The farthest any shipped song is from its nearest other shipped song
/// (at any tempo): a song farther than this from all of them is unlike any
/// the classifier learned from, and its probabilities say little.
pub fn familiar_within() -> f64 {
    static WITHIN: OnceLock<f64> = OnceLock::new();
    *WITHIN.get_or_init(|| {
        let model = classifier();
        let songs = shipped();
        songs
            .iter()
            .filter(|a| a.played_at == 1.0)
            .map(|a| {
                songs
                    .iter()
                    .filter(|b| b.name != a.name)
                    .map(|b| model.distance(&a.example.features, &b.example.features))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    })
}

/// A classifier trained on `songs` with the shipped settings.
pub fn train(songs: &[Song]) -> Option<Classifier> {
    let examples: Vec<Example> = songs.iter().map(|s| s.example.clone()).collect();
    Classifier::train(&examples, C)
}

/// One song classified by a classifier that never heard it.
#[derive(Debug, Clone, PartialEq)]
pub struct LeftOut {
    /// The song's name.
    pub name: String,
    /// Its style.
    pub style: Style,
    /// Per row of the song: the tempo it is played at and the guesses for
    /// it (empty when no other song is left to learn from).
    pub guesses: Vec<(f64, Vec<Guess>)>,
}

impl LeftOut {
    /// The guesses for the song at `rate` times its tempo, if it has a row
    /// there.
    pub fn at(&self, rate: f64) -> Option<&[Guess]> {
        self.guesses
            .iter()
            .find(|(r, _)| *r == rate)
            .map(|(_, g)| g.as_slice())
    }
}

/// Each song's guesses, at each of its tempos, from a classifier trained on
/// all the other songs' rows (leave one song out): what the classifier
/// would say of a song it has never heard.
pub fn leave_one_out(songs: &[Song]) -> Vec<LeftOut> {
    names(songs)
        .into_iter()
        .map(|name| {
            let others: Vec<Song> = songs.iter().filter(|s| s.name != name).cloned().collect();
            let model = train(&others);
            let own: Vec<&Song> = songs.iter().filter(|s| s.name == name).collect();
            LeftOut {
                name: name.to_string(),
                style: own[0].example.style,
                guesses: own
                    .iter()
                    .map(|s| {
                        let g = model
                            .as_ref()
                            .map_or_else(Vec::new, |m| m.guesses(&s.example.features));
                        (s.played_at, g)
                    })
                    .collect(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_table_reads_and_writes_back() {
        let songs = shipped();
        assert!(songs.len() >= 4, "{}", songs.len());
        for style in Style::DATASET {
            assert!(songs.iter().any(|s| s.example.style == style), "{style}");
        }
        let again = read(std::str::from_utf8(&write(songs).unwrap()).unwrap()).unwrap();
        assert_eq!(again.len(), songs.len());
        for (a, b) in again.iter().zip(songs) {
            assert_eq!(a.name, b.name);
            assert!(
                a.example
                    .features
                    .iter()
                    .zip(&b.example.features)
                    .all(|(x, y)| (x - y).abs() < 1e-8)
            );
        }
    }

    #[test]
    fn a_bad_table_says_which_row() {
        let len = crate::hearing::rhythm::len();
        let values = vec!["0.5"; len].join(",");
        let good = format!("name,style,played_at\na,waltz,1,{values}\n");
        assert_eq!(read(&good).unwrap().len(), 1);
        let e = read(&format!("name,style,played_at\na,Waltz!,1,{values}\n")).unwrap_err();
        assert!(e.to_string().contains("row 1"), "{e}");
        let e = read(&format!("name,style,played_at\na,waltz,-1,{values}\n")).unwrap_err();
        assert!(matches!(e, TableError::PlayedAt { row: 1 }), "{e}");
        let e = read("name,style,played_at\na,waltz,1,0.5,NaN\n").unwrap_err();
        assert!(matches!(e, TableError::Signature { row: 1, .. }), "{e}");
    }

    #[test]
    fn each_song_is_at_every_tempo_and_left_out_whole() {
        let songs = shipped();
        assert_eq!(songs.len(), song_count(songs) * PLAYED_AT.len());
        let three: Vec<Song> = songs
            .iter()
            .filter(|s| names(songs)[..3].contains(&s.name.as_str()))
            .cloned()
            .collect();
        let left = leave_one_out(&three);
        assert_eq!(left.len(), 3);
        for (l, name) in left.iter().zip(names(songs)) {
            assert_eq!(l.name, name);
            assert_eq!(l.guesses.len(), PLAYED_AT.len());
            assert!(l.at(1.0).is_some_and(|g| !g.is_empty()));
        }
        let one: Vec<Song> = songs
            .iter()
            .filter(|s| s.name == songs[0].name)
            .cloned()
            .collect();
        assert!(leave_one_out(&one)[0].at(1.0).unwrap().is_empty());
    }

    #[test]
    fn a_songs_rows_are_its_signature_at_each_tempo() {
        let mut mean = vec![0.0; 384];
        mean[0] = 1.0;
        mean[17] = 0.8;
        let rows = rows("a", Style::WALTZ, &mean);
        assert_eq!(rows.len(), PLAYED_AT.len());
        let own = rows.iter().find(|r| r.played_at == 1.0).unwrap();
        assert_eq!(own.example.features, signature_of_mean(&mean));
        assert!(
            rows.iter()
                .all(|r| r.example.style == Style::WALTZ && r.name == "a")
        );
        assert!(rows[0].example.features != rows[2].example.features);
    }
}
