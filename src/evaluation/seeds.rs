//! The evaluation at several seeds, side by side: the rows a change to the
//! dance is judged on (BAS, bar lock, foot skating, FID_k, FID_g and the
//! matching experiment), each method's value at every seed and over all of
//! them. One seed's matching moves by many pairs between seeds of the same
//! dance, so a change of a few pairs is read over seeds; the per-seed values
//! stay beside the pooled one.

use std::fmt::Write;

use serde::Serialize;

use super::evaluate::{Evaluation, Summary};

/// One method over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSeeds {
    /// The method's name.
    pub name: String,
    /// Bailando's BAS at each seed.
    pub bas_bailando: Vec<f64>,
    /// The bar lock R at each seed.
    pub bar_lock: Vec<f64>,
    /// The foot-skating ratio at each seed.
    pub skating_ratio: Vec<f64>,
    /// FID_k at each seed.
    pub fid_k: Vec<Option<f64>>,
    /// FID_g at each seed.
    pub fid_g: Vec<Option<f64>>,
    /// Pairs of the matching experiment won at each seed.
    pub matching_wins: Vec<usize>,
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

/// Pairs of the matching experiment a method won: the sum over the songs of
/// the other songs' dances each one beats.
fn wins(eval: &Evaluation, method: usize) -> usize {
    eval.songs
        .iter()
        .map(|s| s.methods[method].matching_wins)
        .sum()
}

/// The methods of `evals` (one evaluation per seed, all of the same methods)
/// side by side; `None` when there are none or their methods differ.
pub fn across(evals: &[Evaluation]) -> Option<Seeds> {
    let first = evals.first()?;
    let names: Vec<&str> = first.methods.iter().map(|m| m.name.as_str()).collect();
    let same = evals.iter().all(|e| {
        e.matching_pairs == first.matching_pairs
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
        .map(|(k, name)| {
            let each =
                |f: &dyn Fn(&Summary) -> f64| evals.iter().map(|e| f(&e.methods[k])).collect();
            MethodSeeds {
                name: name.to_string(),
                bas_bailando: each(&|s| s.quality.bas_bailando),
                bar_lock: each(&|s| s.quality.bar_lock),
                skating_ratio: each(&|s| s.quality.skating_ratio),
                fid_k: evals.iter().map(|e| e.methods[k].fid_k).collect(),
                fid_g: evals.iter().map(|e| e.methods[k].fid_g).collect(),
                matching_wins: evals.iter().map(|e| wins(e, k)).collect(),
            }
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

/// The table: a row per method and measure, a column per seed, then the
/// mean over the seeds (for matching, the pairs won of all the seeds').
pub fn markdown(seeds: &Seeds) -> String {
    let mut md = String::new();
    let _ = write!(md, "| method | metric |");
    for s in &seeds.seeds {
        let _ = write!(md, " seed {s} |");
    }
    let _ = writeln!(
        md,
        " all seeds | better |\n|---|---|{}---|---|",
        "---:|".repeat(seeds.seeds.len())
    );
    for m in &seeds.methods {
        let some = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
        let rows = [
            ("BAS (Bailando)", some(&m.bas_bailando), 4, "higher"),
            ("bar lock R", some(&m.bar_lock), 3, "higher"),
            ("foot-skating ratio", some(&m.skating_ratio), 3, "lower"),
            ("FID_k", m.fid_k.clone(), 2, "lower"),
            ("FID_g", m.fid_g.clone(), 2, "lower"),
        ];
        for (metric, values, digits, better) in rows {
            let cells: Vec<String> = values.iter().map(|&v| number(v, digits)).collect();
            let _ = writeln!(
                md,
                "| {} | {metric} | {} | {} (mean) | {better} |",
                m.name,
                cells.join(" | "),
                number(mean(&values), digits)
            );
        }
        let cells: Vec<String> = m.matching_wins.iter().map(|w| w.to_string()).collect();
        let _ = writeln!(
            md,
            "| {} | matching, pairs won of {} | {} | {} of {} | higher |",
            m.name,
            seeds.matching_pairs,
            cells.join(" | "),
            m.matching_wins.iter().sum::<usize>(),
            seeds.matching_pairs * seeds.seeds.len()
        );
    }
    md
}
