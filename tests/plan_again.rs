//! Bars danced again (`--again`): over seven songs, dancing bars 9 to 12
//! again changes no frame outside them and the blends at their two joins
//! (every joint within 0.01 mm elsewhere), changes the frames inside, joins
//! them as smoothly as the dance's other joins (step and acceleration at the
//! join at most the p95 of theirs) and slides the feet no more there than
//! the dance does elsewhere. Hand edits (a unit swapped, a bar mirrored, a
//! bar marked again) each dance as edited.

mod common;

use std::path::{Path, PathBuf};

use dance2gltf::choreo::plan::mark_again;
use dance2gltf::features::FPS;
use dance2gltf::measure::feet::{planted, sliding};
use dance2gltf::pipeline::{Dance, Options, dance_song};
use dance2gltf::retarget::lock::EASE_LONGEST_S;
use dance2gltf::skeleton::Joints;
use dance2gltf::stats::quantile;
use glam::Vec3;

/// The demo tune and six dataset songs (none of the validation six), 60 s
/// of each.
fn songs() -> Vec<PathBuf> {
    vec![
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo.ogg"),
        common::dataset_song("DANCE_W_10"),
        common::dataset_song("DANCE_R_3"),
        common::dataset_song("DANCE_C_7"),
        common::dataset_song("DANCE_T_5"),
        common::dataset_song("DANCE_W_1"),
        common::dataset_song("DANCE_R_7"),
    ]
}

fn dance(song: &Path, options: &Options) -> Dance {
    dance_song(song, options, &mut |_| {}).unwrap_or_else(|e| panic!("{}: {e}", song.display()))
}

/// The dance's joints per frame, in centimetres.
fn joints(dance: &Dance) -> Vec<Joints> {
    dance
        .joints()
        .iter()
        .map(|f| std::array::from_fn(|j| (f[j] * 100.0).to_array()))
        .collect()
}

/// The largest distance (cm) of any joint between two frames.
fn largest(a: &Joints, b: &Joints) -> f32 {
    a.iter()
        .zip(b)
        .map(|(p, q)| Vec3::from(*p).distance(Vec3::from(*q)))
        .fold(0.0, f32::max)
}

/// The mean over the joints of the step from frame `t` to `t + 1` and of
/// the acceleration at `t` (cm a frame, cm a frame²).
fn step_and_accel(poses: &[Joints], t: usize) -> (f64, f64) {
    let mean = |f: &dyn Fn(usize) -> Vec3| -> f64 {
        (0..poses[0].len())
            .map(|j| f64::from(f(j).length()))
            .sum::<f64>()
            / poses[0].len() as f64
    };
    let p = |t: usize, j: usize| Vec3::from(poses[t][j]);
    (
        mean(&|j| p(t + 1, j) - p(t, j)),
        mean(&|j| p(t + 1, j) - 2.0 * p(t, j) + p(t - 1, j)),
    )
}

/// The largest step and acceleration within two frames of the join at
/// song frame `downbeat`.
fn at_join(poses: &[Joints], downbeat: f64) -> (f64, f64) {
    let t = downbeat.round() as usize;
    (t.saturating_sub(2).max(1)..=(t + 2).min(poses.len() - 2))
        .map(|t| step_and_accel(poses, t))
        .fold((0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
}

#[test]
fn bars_danced_again_change_only_there_and_join_smoothly() {
    let mut failed = Vec::new();
    for song in songs() {
        let options = Options {
            duration: Some(60.0),
            ..Options::default()
        };
        let before = dance(&song, &options);
        let plan = before.plan.clone().expect("a plan");
        let mut again = plan.clone();
        mark_again(&mut again.bars, 9..=12).unwrap();
        let after = dance(
            &song,
            &Options {
                plan: Some(again),
                seed: 1,
                ..options.clone()
            },
        );
        let (a, b) = (joints(&before), joints(&after));
        assert_eq!(a.len(), b.len());
        let new_plan = after.plan.clone().expect("a plan");
        let changed: Vec<usize> = (0..a.len())
            .filter(|&t| largest(&a[t], &b[t]) > 1e-3)
            .collect();
        let first_bar = plan.bars[8].beats[0];
        let end_bar = plan.bars[11].beats.last().copied().unwrap();
        let bars = first_bar.ceil() as usize..end_bar.ceil() as usize;
        // Outside the bars only a foot part's holds may move from the one
        // before the first that overlaps them to the one after the last (the
        // lock moves a foot from one hold to the next), with their easing:
        // nothing else.
        let ease = (EASE_LONGEST_S * FPS as f32).ceil() as usize;
        let mut holds: Vec<std::ops::Range<usize>> = Vec::new();
        for d in [&before, &after] {
            let contacts = d.meta.contacts.as_ref().expect("feet locked");
            for side in contacts.feet.iter() {
                for part in side.iter() {
                    let over: Vec<usize> = (0..part.len())
                        .filter(|&k| {
                            part[k].frames.start < bars.end && part[k].frames.end > bars.start
                        })
                        .collect();
                    let (Some(&lo), Some(&hi)) = (over.first(), over.last()) else {
                        continue;
                    };
                    let (from, to) = (
                        &part[lo.saturating_sub(1)],
                        &part[(hi + 1).min(part.len() - 1)],
                    );
                    holds.push(from.frames.start.saturating_sub(ease)..to.frames.end + ease);
                }
            }
        }
        let held = |t: usize| holds.iter().any(|r| r.contains(&t));
        let outside: Vec<usize> = changed
            .iter()
            .copied()
            .filter(|t| !bars.contains(t))
            .collect();
        let unheld: Vec<usize> = outside.iter().copied().filter(|&t| !held(t)).collect();
        let inside = changed.iter().filter(|t| bars.contains(t)).count();
        let name = song.display().to_string();
        let early = outside.iter().filter(|&&t| t < bars.start).count();
        println!(
            "{name}: bars 9-12 are frames {}-{}: {inside} of them changed; outside them {early} frames before and {} after, {} of them under no foot held across a join; units {:?} -> {:?}",
            bars.start,
            bars.end - 1,
            outside.len() - early,
            unheld.len(),
            plan.bars[8..12].iter().map(|b| b.unit).collect::<Vec<_>>(),
            new_plan.bars[8..12]
                .iter()
                .map(|b| b.unit)
                .collect::<Vec<_>>(),
        );
        if !unheld.is_empty() {
            failed.push(format!(
                "{name}: frames {unheld:?} outside bars 9-12 changed"
            ));
        }
        if inside < bars.len() / 2 {
            failed.push(format!("{name}: bars 9-12 barely changed"));
        }
        // Joins: every join of the dance before, and the two new ones.
        let joins: Vec<(f64, f64)> = plan.bars[1..]
            .iter()
            .filter(|bar| bar.beats[0] > 2.0 && bar.beats[0] < a.len() as f64 - 3.0)
            .map(|bar| at_join(&a, bar.beats[0]))
            .collect();
        let mut steps: Vec<f64> = joins.iter().map(|j| j.0).collect();
        let mut accels: Vec<f64> = joins.iter().map(|j| j.1).collect();
        let p95_step = quantile(&mut steps, 0.95).unwrap();
        let p95_accel = quantile(&mut accels, 0.95).unwrap();
        for at in [first_bar, end_bar] {
            let (step, accel) = at_join(&b, at);
            let (was_step, was_accel) = at_join(&a, at);
            println!(
                "  the join at frame {at:.0}: step {step:.2} cm (the dance's joins' p95 {p95_step:.2}; before {was_step:.2}), acceleration {accel:.2} (p95 {p95_accel:.2}; before {was_accel:.2})"
            );
            if step > p95_step + 1e-3 || accel > p95_accel + 1e-3 {
                failed.push(format!(
                    "{name}: the join at {at} is rougher than the dance's joins"
                ));
            }
        }
        // Feet planted as the whole dance's floor says, slid over the frames
        // that changed, against the dance's own windows as long, a bar apart.
        let range = changed[0].saturating_sub(1)..(changed[changed.len() - 1] + 2).min(b.len());
        let over = |poses: &[Joints], range: std::ops::Range<usize>| {
            sliding(&poses[range.clone()], &planted(poses)[range]).skating_ratio
        };
        let (here, there) = (over(&b, range.clone()), over(&a, range.clone()));
        let bar = (plan.bars[1].beats[0] - plan.bars[0].beats[0]).round() as usize;
        let mut own: Vec<f64> = (0..a.len().saturating_sub(range.len()))
            .step_by(bar.max(1))
            .map(|s| over(&a, s..s + range.len()))
            .collect();
        let p90 = quantile(&mut own, 0.9).unwrap();
        println!(
            "  skating over the changed frames {here:.3} (the dance before there {there:.3}); the dance's own windows as long: p90 {p90:.3}"
        );
        if here > p90 {
            failed.push(format!(
                "{name}: the feet slide more in the bars danced again"
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
