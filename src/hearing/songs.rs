//! The songs the style classifier learns from: a table of each song's name,
//! style and rhythm signature, shipped in `assets/styles/songs.csv` (made by
//! `dance2gltf analyze-styles --write`), and the leave-one-song-out check
//! of how well the styles are told apart.

use std::sync::OnceLock;

use super::classifier::{C, Classifier, Example, Guess};
use crate::motion::Style;

/// The shipped table: the dataset's songs.
static SHIPPED: &str = include_str!("../../assets/styles/songs.csv");

/// One song of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Song {
    /// Its name (the dataset's sequence name).
    pub name: String,
    /// Its style and rhythm signature.
    pub example: Example,
}

/// Why a table could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// Not CSV, or a row is short.
    #[error("the style table is not CSV with name, style and signature columns: {0}")]
    Csv(#[from] csv::Error),
    /// A style name is not one.
    #[error("the style table's row {row} names the style {name:?}, which is not a style name")]
    Style {
        /// Row number, 1 for the first song.
        row: usize,
        /// The name.
        name: String,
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

/// Reads a table (a header, then `name,style,v1,...,vN` per song).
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
        let features: Vec<f64> = record
            .iter()
            .skip(2)
            .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .filter(|f: &Vec<f64>| f.len() == len)
            .ok_or(TableError::Signature { row, len })?;
        songs.push(Song {
            name,
            example: Example { style, features },
        });
    }
    Ok(songs)
}

/// Writes a table that [`read`] reads back.
pub fn write(songs: &[Song]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["name".to_string(), "style".to_string()];
    let edges = super::rhythm::edges();
    header.extend(edges.windows(2).map(|b| format!("lags_{}_{}", b[0], b[1])));
    writer.write_record(&header)?;
    for song in songs {
        let mut row = vec![song.name.clone(), song.example.style.name().to_string()];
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

/// The farthest any shipped song is from its nearest other shipped song: a
/// song farther than this from all of them is unlike any the classifier
/// learned from, and its probabilities say little.
pub fn familiar_within() -> f64 {
    static WITHIN: OnceLock<f64> = OnceLock::new();
    *WITHIN.get_or_init(|| {
        let model = classifier();
        let songs = shipped();
        songs
            .iter()
            .enumerate()
            .map(|(i, a)| {
                songs
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, b)| model.distance(&a.example.features, &b.example.features))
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

/// Each song's guesses from a classifier trained on all the other songs
/// (leave one song out): what the classifier would say of a song it has
/// never heard. Empty guesses when no other song is left.
pub fn leave_one_out(songs: &[Song]) -> Vec<Vec<Guess>> {
    (0..songs.len())
        .map(|i| {
            let others: Vec<Song> = songs
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, s)| s.clone())
                .collect();
            train(&others).map_or_else(Vec::new, |c| c.guesses(&songs[i].example.features))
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
        let good = format!("name,style\na,waltz,{values}\n");
        assert_eq!(read(&good).unwrap().len(), 1);
        let e = read(&format!("name,style\na,Waltz!,{values}\n")).unwrap_err();
        assert!(e.to_string().contains("row 1"), "{e}");
        let e = read("name,style\na,waltz,0.5,NaN\n").unwrap_err();
        assert!(matches!(e, TableError::Signature { row: 1, .. }), "{e}");
    }

    #[test]
    fn leaving_each_song_out_keeps_the_others() {
        let songs = shipped();
        let guesses = leave_one_out(&songs[..3]);
        assert_eq!(guesses.len(), 3);
        assert!(leave_one_out(&songs[..1])[0].is_empty());
    }
}
