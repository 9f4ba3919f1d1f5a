//! The evaluation at several seeds, side by side: the rows a change to the
//! dance is judged on (BAS, bar lock, foot skating, FID_k, FID_g and the
//! matching experiment), each method's value at every seed and over all of
//! them. One seed's matching moves by many pairs between seeds of the same
//! dance, so a change of a few pairs is read over seeds; the per-seed values
//! stay beside the pooled one. [`super::markdown`] renders them.

use serde::Serialize;

use super::quality::MotionQuality;
use super::results::Evaluation;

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
    /// The real-or-generated test's balanced accuracy (the better
    /// classifier's, pooled over the songs) at each seed.
    pub real_or_generated: Vec<Option<f64>>,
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
    /// The real-or-generated test's balanced accuracy on the song's clips
    /// (the better classifier's) at each seed.
    pub real_or_generated: Vec<Option<f64>>,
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
            real_or_generated: evals
                .iter()
                .map(|e| e.methods[k].detection.as_ref().map(|d| d.pooled()))
                .collect(),
            songs: (0..songs.len())
                .map(|i| SongSeeds {
                    name: songs[i].to_string(),
                    at: AtSeeds::of(
                        evals,
                        |e| &e.songs[i].methods[k].quality,
                        |e| e.songs[i].methods[k].matching_wins,
                    ),
                    matching_pairs: first.songs[i].matching_others,
                    real_or_generated: evals
                        .iter()
                        .map(|e| {
                            let d = e.methods[k].detection.as_ref()?;
                            let at = d.songs.iter().position(|n| n == songs[i])?;
                            d.per_song().get(at).copied()
                        })
                        .collect(),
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
