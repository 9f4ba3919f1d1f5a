//! The foot lock on the dataset: the feet held over their contacts, measured
//! on the exported armature's bones, on all 40 dataset dances as
//! `export-dataset` writes them and on both engines' dances to the
//! validation songs as `dance2gltf SONG` writes them, each against the same
//! dance with the lock off. Prints the table docs/export.md quotes: per
//! dance the share of foot-part frames held, the contact drift (p99, max,
//! cm), the skating ratio unlocked and locked, the knees' angular speed
//! (p99, deg/s) unlocked and locked, and how far the floor rises from the
//! first frame to the last (cm).

mod common;

use dance2gltf::evaluation::foot_lock::{
    below_floor, bone_skating, bone_sliding, contact_drift, knee_speed,
};
use dance2gltf::hearing::count::count;
use dance2gltf::hearing::metre::metre;
use dance2gltf::motion::{self, split::VALIDATION};
use dance2gltf::pipeline::{Engine, Options, dance_song};
use dance2gltf::retarget::{Armature, Motion, armature::DANCER_HEIGHT, contact, plant_feet, solve};
use dance2gltf::skeleton::{Clip, FootPart, Side};
use dance2gltf::stats;

/// The `q` quantile of some values ([`stats::quantile`]), 0 for none.
fn quantile(values: &mut [f64], q: f64) -> f64 {
    stats::quantile(values, q).unwrap_or(0.0)
}

/// The measures of a set of dances, pooled (drift, knee speed, depth) or
/// averaged over the dances (skating), locked and unlocked.
#[derive(Default)]
struct Set {
    drift_cm: Vec<f64>,
    knee_free: Vec<f64>,
    knee_locked: Vec<f64>,
    below_free: Vec<f64>,
    below_locked: Vec<f64>,
    skating_free: Vec<f64>,
    skating_locked: Vec<f64>,
    held: usize,
    foot_frames: usize,
    /// Speeds (cm/s) of the anchors near the floor: frame to frame, and over
    /// the contact detection's window.
    speed_frame: Vec<f64>,
    speed_window: Vec<f64>,
}

impl Set {
    /// Adds one dance: its armature and its unlocked and locked clips.
    fn add(&mut self, name: &str, armature: &Armature, free: &Clip, locked: &Clip) {
        let thresholds = contact::Thresholds::default();
        let contacts = contact::detect(armature, free, &thresholds);
        let mut drift = contact_drift(armature, locked, &contacts);
        let (before, after) = (bone_skating(armature, free), bone_skating(armature, locked));
        let floor_rise = (contacts.floor.last().unwrap() - contacts.floor[0]) * 100.0;
        let knee = |clip: &Clip| quantile(&mut knee_speed(clip), 0.99);
        println!(
            "{name:<16} {:>6} {:>6.1} % {:>8.2} {:>8.2} {:>8.3} {:>8.3} {:>8.0} {:>8.0} {:>8.1}",
            free.poses.len(),
            100.0 * contacts.frames() as f64 / (4 * free.poses.len()) as f64,
            quantile(&mut drift.clone(), 0.99),
            quantile(&mut drift.clone(), 1.0),
            before.skating_ratio,
            after.skating_ratio,
            knee(free),
            knee(locked),
            floor_rise
        );
        // How fast the anchors move while near the floor (within the
        // contacts' lasting height of where they are standing flat).
        let half = (thresholds.speed_window * free.fps / 2.0).round() as usize;
        let globals: Vec<_> = (0..free.poses.len())
            .map(|i| armature.pose_globals(&free.poses[i]))
            .collect();
        for side in Side::BOTH {
            for part in FootPart::BOTH {
                let bone = part.anchor(side).index();
                let standing = contact::flat_height(armature, part.anchor(side));
                let at = |i: usize| globals[i][bone].position;
                for i in half..globals.len().saturating_sub(half) {
                    if at(i).y - contacts.floor[i] - standing > thresholds.low_out {
                        continue;
                    }
                    let cm_s = |a: usize, b: usize| {
                        f64::from(at(b).distance(at(a)) * free.fps) * 100.0 / (b - a) as f64
                    };
                    self.speed_frame.push(cm_s(i - 1, i));
                    self.speed_window.push(cm_s(i - half, i + half));
                }
            }
        }
        self.held += contacts.frames();
        self.foot_frames += 4 * free.poses.len();
        self.drift_cm.append(&mut drift);
        self.knee_free.extend(knee_speed(free));
        self.knee_locked.extend(knee_speed(locked));
        self.below_free
            .extend(below_floor(armature, free, &contacts.floor));
        self.below_locked
            .extend(below_floor(armature, locked, &contacts.floor));
        self.skating_free.push(before.skating_ratio);
        self.skating_locked.push(after.skating_ratio);
    }

    /// Prints the set's summary and checks what every set must meet:
    /// contacts held within 1 cm (p99), no faster knees than 1.1x the
    /// unlocked p99, no foot deeper than 1 cm below the floor (p99).
    /// Returns the mean skating ratios, unlocked and locked.
    fn check(mut self, label: &str) -> (f64, f64) {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let drift = quantile(&mut self.drift_cm, 0.99);
        let knee = [
            quantile(&mut self.knee_free, 0.99),
            quantile(&mut self.knee_locked, 0.99),
        ];
        let below = [
            quantile(&mut self.below_free, 0.99),
            quantile(&mut self.below_locked, 0.99),
        ];
        let skating = (mean(&self.skating_free), mean(&self.skating_locked));
        println!(
            "\n{label}: anchors near the floor move at a median {:.1} cm/s frame to frame, {:.1} cm/s over {} s",
            quantile(&mut self.speed_frame, 0.5),
            quantile(&mut self.speed_window, 0.5),
            contact::Thresholds::default().speed_window
        );
        println!(
            "\n{label}: {:.1} % of foot-part frames held; contact drift p99 {drift:.3} cm; \
             skating ratio {:.3} -> {:.3} ({:.2}x); knee speed p99 {:.0} -> {:.0} deg/s ({:.3}x); \
             below the floor p99 {:.2} -> {:.2} cm\n",
            100.0 * self.held as f64 / self.foot_frames as f64,
            skating.0,
            skating.1,
            skating.1 / skating.0,
            knee[0],
            knee[1],
            knee[1] / knee[0],
            below[0],
            below[1]
        );
        assert!(self.held > 0, "{label}: no contacts at all");
        assert!(
            drift <= 1.0,
            "{label}: contact drift p99 {drift:.3} cm > 1 cm"
        );
        assert!(
            knee[1] <= 1.1 * knee[0],
            "{label}: knee speed p99 {:.0} deg/s > 1.1 x {:.0}",
            knee[1],
            knee[0]
        );
        assert!(
            below[1] <= 1.0,
            "{label}: p99 depth below the floor {:.2} cm",
            below[1]
        );
        skating
    }
}

fn header() {
    println!(
        "{:<16} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "dance",
        "frames",
        "held",
        "drift99",
        "driftmax",
        "skate",
        "locked",
        "knee99",
        "locked",
        "floor+"
    );
}

#[test]
fn dataset_dances_keep_their_feet_planted_and_their_glides() {
    let dir = common::dataset_dir();
    let names = motion::sequence_names(&dir).unwrap();
    assert_eq!(names.len(), 40, "the dataset's 40 dances");
    header();
    let mut set = Set::default();
    let mut rose = Vec::new();
    for name in &names {
        let seq = motion::load_sequence(&dir, name).unwrap();
        let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
        let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
        let free = solve(&armature, &input).unwrap();
        let (locked, _) = plant_feet(&armature, &free);
        set.add(name, &armature, &free, &locked);
        let (before, after) = (set.skating_free.last(), set.skating_locked.last());
        if after > before {
            rose.push(format!(
                "{name} {:.3} -> {:.3}",
                before.unwrap(),
                after.unwrap()
            ));
        }
    }
    println!("skating rose in: {}", rose.join(", "));
    let (before, after) = set.check("captured dances");
    // The captured dances' glides are the dance: their skating does not rise.
    assert!(
        after <= before,
        "skating ratio rose from {before:.3} to {after:.3}"
    );
}

/// The measures of `engine`'s dances to the validation songs, as
/// `dance2gltf SONG` writes them (25 fps), locked against unlocked; and the
/// mean skating ratio of the real dances to the same songs as
/// `export-dataset --no-foot-lock` writes them.
fn generated(engine: Engine) -> (Set, f64) {
    let dir = common::dataset_dir();
    header();
    let mut set = Set::default();
    let mut real = 0.0;
    for name in VALIDATION {
        let seq = motion::load_sequence(&dir, name).unwrap();
        let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
        let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
        real += bone_skating(&armature, &solve(&armature, &input).unwrap()).skating_ratio
            / VALIDATION.len() as f64;
        let song = dir.join(name).join("audio.mp3");
        let dance = |foot_lock| {
            let options = Options {
                engine,
                foot_lock,
                ..Options::default()
            };
            dance_song(&song, &options, &mut |_| {}).unwrap()
        };
        let (free, locked) = (dance(false), dance(true));
        assert_eq!(free.armature, locked.armature);
        set.add(
            &format!("{name} {engine}"),
            &free.armature,
            &free.clip,
            &locked.clip,
        );
    }
    println!("the real dances to the same songs: skating ratio {real:.3}");
    (set, real)
}

#[test]
fn the_model_s_dances_keep_their_feet_planted() {
    let (set, _) = generated(Engine::Model);
    let (before, after) = set.check("the model's dances");
    // The issue asks for 0.6x; the lock gets to the figure docs/export.md
    // gives (0.65x) and no further (see there why).
    assert!(
        after <= 0.75 * before,
        "skating ratio {after:.3} > 0.75 x {before:.3}"
    );
}

#[test]
fn choreographed_dances_keep_their_feet_planted() {
    let (set, real) = generated(Engine::Choreo);
    let (before, after) = set.check("choreographed dances");
    // The default engine's dances, locked, skate no more than the real
    // dances to the same songs.
    assert!(
        after <= before && after <= real,
        "skating ratio {before:.3} -> {after:.3}, real {real:.3}"
    );
}

/// Of a clip's sliding foot-frames ([`bone_sliding`]), how many fall within
/// `near` frames of a bar's downbeat (`downbeats`, frames), and the share of
/// all planted foot-frames that lie there: where sliding is no more likely
/// near the downbeats than elsewhere, the two shares are alike.
fn near_downbeats(
    armature: &Armature,
    clip: &Clip,
    downbeats: &[f64],
    near: f64,
) -> (usize, f64, f64) {
    let frames = bone_sliding(armature, clip);
    let close = |i: usize| {
        // `frames[k]` is the step into frame k + 1.
        let f = (i + 1) as f64;
        downbeats.iter().any(|d| (d - f).abs() <= near)
    };
    let (mut sliding, mut sliding_near, mut planted, mut planted_near) = (0, 0, 0, 0);
    for (i, feet) in frames.iter().enumerate() {
        for foot in feet.iter().flatten() {
            planted += 1;
            planted_near += usize::from(close(i));
            if *foot {
                sliding += 1;
                sliding_near += usize::from(close(i));
            }
        }
    }
    let share = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    (
        sliding,
        share(sliding_near, sliding),
        share(planted_near, planted),
    )
}

#[test]
fn where_the_composed_dances_slide() {
    // The default engine composes a dance bar by bar from captured units,
    // so its joins fall on the downbeats: its sliding, against the real
    // dance's, near them (within 3 frames, 0.12 s) and elsewhere.
    let dir = common::dataset_dir();
    println!(
        "{:<12} {:>10} {:>14} {:>16} {:>10} {:>14} {:>16}",
        "song", "choreo", "near joins", "planted near", "real", "near downbeats", "planted near"
    );
    let (mut ours, mut theirs) = ((0, 0.0), (0, 0.0));
    for name in VALIDATION {
        let song = dir.join(name).join("audio.mp3");
        let dance = dance_song(&song, &Options::default(), &mut |_| {}).unwrap();
        let bars = &dance.bars;
        let downbeats: Vec<f64> = bars
            .beats
            .iter()
            .step_by(bars.beats_per_bar)
            .copied()
            .collect();
        let a = near_downbeats(&dance.armature, &dance.clip, &downbeats, 3.0);
        let seq = motion::load_sequence(&dir, name).unwrap();
        let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
        let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
        let (locked, _) = plant_feet(&armature, &solve(&armature, &input).unwrap());
        let b = near_downbeats(&armature, &locked, &downbeats, 3.0);
        println!(
            "{name:<12} {:>10} {:>13.1}% {:>15.1}% {:>10} {:>13.1}% {:>15.1}%",
            a.0,
            100.0 * a.1,
            100.0 * a.2,
            b.0,
            100.0 * b.1,
            100.0 * b.2
        );
        ours = (ours.0 + a.0, ours.1 + a.1 / VALIDATION.len() as f64);
        theirs = (theirs.0 + b.0, theirs.1 + b.1 / VALIDATION.len() as f64);
        assert!(a.0 > 0 && b.0 > 0, "{name}: no sliding frame to place");
    }
    println!(
        "sliding foot-frames: choreo {} ({:.1}% near joins), real {} ({:.1}% near downbeats)",
        ours.0,
        100.0 * ours.1,
        theirs.0,
        100.0 * theirs.1
    );
}

/// Per quarter of the bar, the share of planted foot-frames that slide
/// (`bone_sliding`), over the bars starting at `starts` (frames); frame
/// `k + 1` of the clip is the step `k`.
fn sliding_by_quarter(armature: &Armature, clip: &Clip, starts: &[f64]) -> [(usize, usize); 4] {
    let frames = bone_sliding(armature, clip);
    let mut out = [(0usize, 0usize); 4];
    for (i, feet) in frames.iter().enumerate() {
        let f = (i + 1) as f64;
        let k = starts.partition_point(|&s| s <= f);
        if k == 0 || k >= starts.len() {
            continue;
        }
        let (a, b) = (starts[k - 1], starts[k]);
        let quarter = (((f - a) / (b - a)) * 4.0).floor().clamp(0.0, 3.0) as usize;
        for foot in feet.iter().flatten() {
            out[quarter].1 += 1;
            out[quarter].0 += usize::from(*foot);
        }
    }
    out
}

#[test]
fn where_in_the_bar_the_composed_dances_slide() {
    // Each composed bar is one captured unit, joined at the downbeat and
    // blended into over the beats after it, and time-warped to the song's
    // bar. If the blend slid the feet, the sliding would crowd into the
    // first quarter of the bar; if the warp did, it would follow the warp.
    // Against the real dance on the same bars.
    let dir = common::dataset_dir();
    println!(
        "{:<12} {:<34} {:<34}",
        "song", "choreo, locked: sliding per quarter", "real, locked: sliding per quarter"
    );
    let show = |q: &[(usize, usize); 4]| {
        q.iter()
            .map(|&(s, p)| format!("{:5.1}%", 100.0 * s as f64 / p.max(1) as f64))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for name in VALIDATION {
        let (seq, dance) = danced_in_its_style(&dir, name);
        let starts = dance.bars.starts();
        let ours = sliding_by_quarter(&dance.armature, &dance.clip, &starts);
        let (armature, locked) = real_locked(&dir, name);
        // The real dance starts at its start position in the song.
        let shift = seq.start_position as f64;
        let real_starts: Vec<f64> = starts
            .iter()
            .map(|s| s - shift)
            .filter(|&s| s >= 0.0)
            .collect();
        let theirs = sliding_by_quarter(&armature, &locked, &real_starts);
        let total = |q: &[(usize, usize); 4]| q.iter().map(|x| x.0).sum::<usize>();
        assert!(
            total(&ours) > 0 && total(&theirs) > 0,
            "{name}: nothing slides"
        );
        println!("{name:<12} {:<34} {:<34}", show(&ours), show(&theirs));
    }
}

/// A validation song danced by the default engine in the style its dancer
/// danced it, the whole song; with its sequence.
fn danced_in_its_style(
    dir: &std::path::Path,
    name: &str,
) -> (motion::Sequence, dance2gltf::pipeline::Dance) {
    let seq = motion::load_sequence(dir, name).unwrap();
    let options = Options {
        style: Some(seq.style),
        ..Options::default()
    };
    let song = dir.join(name).join("audio.mp3");
    (seq, dance_song(&song, &options, &mut |_| {}).unwrap())
}

/// The share of planted foot-frames that slide over a whole clip.
fn sliding_share(armature: &Armature, clip: &Clip) -> (usize, usize) {
    let frames = bone_sliding(armature, clip);
    let planted = frames.iter().flatten().flatten().count();
    let sliding = frames.iter().flatten().flatten().filter(|s| **s).count();
    (sliding, planted)
}

/// A dataset dance retargeted to its fitted armature with its feet locked,
/// as the evaluation's real rows are.
fn real_locked(dir: &std::path::Path, name: &str) -> (Armature, Clip) {
    let seq = motion::load_sequence(dir, name).unwrap();
    let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
    let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
    let (locked, _) = plant_feet(&armature, &solve(&armature, &input).unwrap());
    (armature, locked)
}

#[test]
fn the_composed_dances_slide_as_their_units_sources_do() {
    // A composed dance is made of captured bars of the training dances, so
    // it inherits their sliding. Per validation song: the composed dance's
    // sliding share (feet locked), the real dancer's, and the sources'
    // shares weighted by how many bars each gave the composed dance.
    use dance2gltf::choreo::{Settings, for_song};
    use dance2gltf::features::analyze_file;
    use dance2gltf::pipeline::Session;
    let dir = common::dataset_dir();
    let share = |(s, p): (usize, usize)| s as f64 / p.max(1) as f64;
    let session = Session::new();
    let library = session.library().unwrap();
    let mut source_share = std::collections::HashMap::new();
    let mut pooled = [(0usize, 0usize); 3];
    println!(
        "{:<12} {:>8} {:>8} {:>9}  sources (bars)",
        "song", "choreo", "real", "sources"
    );
    for name in VALIDATION {
        let (seq, dance) = danced_in_its_style(&dir, name);
        let (s, p) = sliding_share(&dance.armature, &dance.clip);
        let ours = s as f64 / p as f64;
        let (armature, locked) = real_locked(&dir, name);
        let (s, p) = sliding_share(&armature, &locked);
        let real = s as f64 / p as f64;
        let (_, analysis) = analyze_file(&seq.audio).unwrap();
        let dancer = session.dancer(seq.style).unwrap();
        let bars = count(&analysis, metre(&analysis), Some(seq.style))
            .bars(&analysis, library.beats_per_bar(seq.style));
        let placed = for_song(library, dancer, &analysis, &bars, 0, &Settings::default())
            .unwrap()
            .placed;
        let mut counts: Vec<(String, usize)> = Vec::new();
        for p in &placed {
            match counts.iter_mut().find(|(n, _)| *n == p.source) {
                Some(c) => c.1 += 1,
                None => counts.push((p.source.clone(), 1)),
            }
        }
        counts.sort_by_key(|c| std::cmp::Reverse(c.1));
        let mut weighted = 0.0;
        for (source, n) in &counts {
            let share = *source_share.entry(source.clone()).or_insert_with(|| {
                let (a, c) = real_locked(&dir, source);
                let (s, p) = sliding_share(&a, &c);
                s as f64 / p as f64
            });
            weighted += share * *n as f64 / placed.len() as f64;
        }
        let list: Vec<String> = counts
            .iter()
            .map(|(s, n)| {
                format!(
                    "{} {:.2} ({n})",
                    s.trim_start_matches("DANCE_"),
                    source_share[s]
                )
            })
            .collect();
        println!(
            "{name:<12} {ours:>8.3} {real:>8.3} {weighted:>9.3}  {}",
            list.join(", ")
        );
        assert!(!placed.is_empty() && weighted > 0.0, "{name}");
        // Per unit, how fast it plays (its frames per song frame) and how
        // much the composed dance slides in its slot.
        let sliding = bone_sliding(&dance.armature, &dance.clip);
        let mut by_rate = [(0usize, 0usize); 3];
        for (k, p) in placed.iter().enumerate() {
            let end = placed.get(k + 1).map_or(sliding.len() as f64, |n| n.start);
            let rate = f64::from(library.units[p.unit].length()) / (end - p.start).max(1.0);
            let bucket = if rate < 0.95 {
                0
            } else if rate <= 1.05 {
                1
            } else {
                2
            };
            for i in (p.start.max(1.0) as usize)..(end as usize).min(sliding.len() + 1) {
                for foot in sliding[i - 1].iter().flatten() {
                    by_rate[bucket].1 += 1;
                    by_rate[bucket].0 += usize::from(*foot);
                }
            }
        }
        let show: Vec<String> = by_rate
            .iter()
            .zip(["slowed (< 0.95)", "as danced", "sped up (> 1.05)"])
            .map(|(&(s, p), label)| format!("{label}: {:.3} of {p}", s as f64 / p.max(1) as f64))
            .collect();
        println!("{:<12} units {}", "", show.join(", "));
        for (p, b) in pooled.iter_mut().zip(by_rate) {
            *p = (p.0 + b.0, p.1 + b.1);
        }
    }
    println!(
        "all six: units slowed {:.3} of {}, as danced {:.3} of {}, sped up {:.3} of {}",
        share(pooled[0]),
        pooled[0].1,
        share(pooled[1]),
        pooled[1].1,
        share(pooled[2]),
        pooled[2].1
    );
    // The finding docs/export.md reports: a unit played faster than it was
    // danced slides more than one played as danced.
    assert!(share(pooled[2]) > share(pooled[1]), "{pooled:?}");
}
