//! The evaluation at several seeds, side by side: the rows a change to the
//! dance is judged on (BAS, bar lock, foot skating, FID_k, FID_g and the
//! matching experiment), each method's value at every seed and over all of
//! them. One seed's matching moves by many pairs between seeds of the same
//! dance, so a change of a few pairs is read over seeds; the per-seed values
//! stay beside the pooled one.

use std::fmt::Write;

use serde::Serialize;

use super::evaluate::{Evaluation, MotionQuality};

/// The measures of one dance, or of one method's dances over the songs, at
/// each seed.
#[derive(Clone, Debug, Serialize)]
pub struct AtSeeds {
    /// Bailando's BAS at each seed.
    pub bas_bailando: Vec<f64>,
    /// The bar lock R at each seed.
    pub bar_lock: Vec<f64>,
    /// The foot-skating ratio at each seed.
    pub skating_ratio: Vec<f64>,
    /// Pairs of the matching experiment won at each seed.
    pub matching_wins: Vec<usize>,
}

impl AtSeeds {
    /// Reads each measure off `quality` and the pairs won off `wins`, for
    /// each of `evals`.
    fn of<'a>(
        evals: &'a [Evaluation],
        quality: impl Fn(&'a Evaluation) -> &'a MotionQuality,
        wins: impl Fn(&'a Evaluation) -> usize,
    ) -> AtSeeds {
        let each = |f: fn(&MotionQuality) -> f64| evals.iter().map(|e| f(quality(e))).collect();
        AtSeeds {
            bas_bailando: each(|q| q.bas_bailando),
            bar_lock: each(|q| q.bar_lock),
            skating_ratio: each(|q| q.skating_ratio),
            matching_wins: evals.iter().map(wins).collect(),
        }
    }
}

/// One method over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSeeds {
    /// The method's name.
    pub name: String,
    /// Its means over the songs, and its pairs won of all the songs'.
    #[serde(flatten)]
    pub at: AtSeeds,
    /// FID_k at each seed.
    pub fid_k: Vec<Option<f64>>,
    /// FID_g at each seed.
    pub fid_g: Vec<Option<f64>>,
    /// Each validation song, in the evaluations' order.
    pub songs: Vec<SongSeeds>,
}

/// One method's dance of one song over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct SongSeeds {
    /// The song's sequence name.
    pub name: String,
    /// Its measures, and the pairs it won.
    #[serde(flatten)]
    pub at: AtSeeds,
    /// Its pairs in each seed's matching experiment (the other songs of its
    /// style).
    pub matching_pairs: usize,
}

/// The methods of evaluations made at several seeds.
#[derive(Clone, Debug, Serialize)]
pub struct Seeds {
    /// The seeds, in the evaluations' order.
    pub seeds: Vec<u64>,
    /// Pairs in each seed's matching experiment.
    pub matching_pairs: usize,
    /// Each method, in the evaluations' order.
    pub methods: Vec<MethodSeeds>,
}

/// The methods of `evals` (one evaluation per seed, all of the same methods
/// and songs) side by side; `None` when there are none or they differ.
pub fn across(evals: &[Evaluation]) -> Option<Seeds> {
    let first = evals.first()?;
    let names: Vec<&str> = first.methods.iter().map(|m| m.name.as_str()).collect();
    let songs: Vec<&str> = first.songs.iter().map(|s| s.name.as_str()).collect();
    let same = evals.iter().all(|e| {
        e.matching_pairs == first.matching_pairs
            && e.songs
                .iter()
                .map(|s| s.name.as_str())
                .eq(songs.iter().copied())
            && e.methods
                .iter()
                .map(|m| m.name.as_str())
                .eq(names.iter().copied())
    });
    if !same {
        return None;
    }
    let methods = names
        .iter()
        .enumerate()
        .map(|(k, name)| MethodSeeds {
            name: name.to_string(),
            at: AtSeeds::of(
                evals,
                |e| &e.methods[k].quality,
                |e| e.songs.iter().map(|s| s.methods[k].matching_wins).sum(),
            ),
            fid_k: evals.iter().map(|e| e.methods[k].fid_k).collect(),
            fid_g: evals.iter().map(|e| e.methods[k].fid_g).collect(),
            songs: (0..songs.len())
                .map(|i| SongSeeds {
                    name: songs[i].to_string(),
                    at: AtSeeds::of(
                        evals,
                        |e| &e.songs[i].methods[k].quality,
                        |e| e.songs[i].methods[k].matching_wins,
                    ),
                    matching_pairs: first.songs[i].matching_others,
                })
                .collect(),
        })
        .collect();
    Some(Seeds {
        seeds: evals.iter().map(|e| e.seed).collect(),
        matching_pairs: first.matching_pairs,
        methods,
    })
}

/// The mean of the finite values, `None` if any is missing.
fn mean(values: &[Option<f64>]) -> Option<f64> {
    let all: Option<Vec<f64>> = values.iter().map(|v| v.filter(|x| x.is_finite())).collect();
    all.filter(|a| !a.is_empty())
        .map(|a| a.iter().sum::<f64>() / a.len() as f64)
}

fn number(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".to_string(), |v| format!("{v:.digits$}"))
}

/// A table's head: `first` (what a row is), the metric, a column per seed,
/// the seeds together and what is better.
fn table_head(first: &str, seeds: &[u64]) -> String {
    let mut md = format!("| {first} | metric |");
    for s in seeds {
        let _ = write!(md, " seed {s} |");
    }
    let _ = writeln!(
        md,
        " all seeds | better |\n|---|---|{}---|---|",
        "---:|".repeat(seeds.len())
    );
    md
}

/// Writes a row: the row's `who`, the metric, each seed's value, the mean
/// and what is better.
fn row(
    md: &mut String,
    who: &str,
    metric: &str,
    values: &[Option<f64>],
    digits: usize,
    better: &str,
) {
    let cells: Vec<String> = values.iter().map(|&v| number(v, digits)).collect();
    let _ = writeln!(
        md,
        "| {who} | {metric} | {} | {} (mean) | {better} |",
        cells.join(" | "),
        number(mean(values), digits)
    );
}

/// Writes `at`'s rows for `who`: BAS, bar lock and skating, then `extra`'s
/// rows, then the pairs won, of `pairs` at each seed.
fn rows(md: &mut String, who: &str, at: &AtSeeds, extra: &[(&str, &[Option<f64>])], pairs: usize) {
    let some = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
    row(
        md,
        who,
        "BAS (Bailando)",
        &some(&at.bas_bailando),
        4,
        "higher",
    );
    row(md, who, "bar lock R", &some(&at.bar_lock), 3, "higher");
    row(
        md,
        who,
        "foot-skating ratio",
        &some(&at.skating_ratio),
        3,
        "lower",
    );
    for (metric, values) in extra {
        row(md, who, metric, values, 2, "lower");
    }
    let cells: Vec<String> = at.matching_wins.iter().map(|w| w.to_string()).collect();
    let _ = writeln!(
        md,
        "| {who} | matching, pairs won of {pairs} | {} | {} of {} | higher |",
        cells.join(" | "),
        at.matching_wins.iter().sum::<usize>(),
        pairs * at.matching_wins.len()
    );
}

/// The table: a row per method and measure, a column per seed, then the
/// mean over the seeds (for matching, the pairs won of all the seeds').
pub fn markdown(seeds: &Seeds) -> String {
    let mut md = table_head("method", &seeds.seeds);
    for m in &seeds.methods {
        let fid = [("FID_k", m.fid_k.as_slice()), ("FID_g", m.fid_g.as_slice())];
        rows(&mut md, &m.name, &m.at, &fid, seeds.matching_pairs);
    }
    md
}

/// The method called `method` song by song: a row per song and measure, a
/// column per seed, then the mean over the seeds (for matching, the song's
/// pairs won of all the seeds'); `None` without that method.
pub fn songs_markdown(seeds: &Seeds, method: &str) -> Option<String> {
    let m = seeds.methods.iter().find(|m| m.name == method)?;
    let mut md = table_head("song", &seeds.seeds);
    for song in &m.songs {
        let name = song.name.replace("DANCE_", "");
        rows(&mut md, &name, &song.at, &[], song.matching_pairs);
    }
    Some(md)
}
