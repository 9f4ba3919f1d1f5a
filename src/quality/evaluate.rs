//! The evaluation of a model on the dataset's validation songs: every metric
//! of [`super`] for the generated dance and the real one on the same songs,
//! the distribution distances to the training dances, and the paper's
//! matching experiment.

use std::collections::HashMap;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use crate::model::ModelFile;
use crate::model::config::CONTROL_DIMS;
use crate::model::eval::{DatasetSong, validate};
use crate::model::infer::dance;
use crate::model::loss::joint_speed;
use crate::model::song::BEAT_ONSET;
use crate::motion::root::Start;
use crate::motion::split::VALIDATION;
use crate::motion::target::{Target, world_joints};
use crate::motion::{MotionFeatures, Part, Sequence, load_all, spur};

use super::Pose;
use super::beats::{
    SMOOTH_FRAMES, bas_bailando, bas_fact, beat_profile, gaussian_smooth, kinematic_beats,
    mean_joint_speed, speed_at_beats,
};
use super::body::{bone_variation, jerk};
use super::feet::{floor, pfc, skating};
use super::fid::{Normaliser, clips, diversity, frechet_distance, kinetic_features};
use super::geometric::{Scale, geometric_features};

/// Length of the clips the feature distributions are made of: 10 s.
pub const CLIP_FRAMES: usize = 250;

/// Frames either side of a beat the beat profile spans.
pub const PROFILE_RADIUS: usize = 6;

/// PFC is reported × 10⁴, as EDGE does.
pub const PFC_SCALE: f64 = 1e4;

/// The per-dance measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MotionQuality {
    /// Mean joint speed relative to the pelvis, facing-normalised (cm/s).
    pub joint_speed_cm_s: f64,
    /// Kinematic beats (Bailando's) per minute.
    pub kinematic_beats_per_min: f64,
    /// Bailando's beat alignment score (mean over music beats).
    pub bas_bailando: f64,
    /// FACT's beat alignment score (mean over kinematic beats).
    pub bas_fact: f64,
    /// Smoothed joint speed at the music beats over its mean (below 1: the
    /// dance slows on the beats).
    pub speed_at_beats: f64,
    /// EDGE's physical foot contact score × 10⁴ (lower is better).
    pub pfc: f64,
    /// Share of foot-frames with the foot planted.
    pub planted_share: f64,
    /// Share of planted foot-frames that slide.
    pub skating_ratio: f64,
    /// Mean standard deviation of the bone lengths (cm).
    pub bone_std_cm: f64,
    /// Mean coefficient of variation of the bone lengths (%).
    pub bone_cv_percent: f64,
    /// Mean jerk of the joints (m/s³).
    pub jerk_m_s3: f64,
}

impl MotionQuality {
    /// The measures of a dance: its target frames (for the joint speed), its
    /// world joints and the music beats as frames of the dance.
    pub fn of(targets: &[Target], poses: &[Pose], beats: &[usize]) -> MotionQuality {
        let skate = skating(poses);
        let bones = bone_variation(poses);
        MotionQuality {
            joint_speed_cm_s: joint_speed(targets),
            kinematic_beats_per_min: beat_rate(poses),
            bas_bailando: bas_bailando(poses, beats),
            bas_fact: bas_fact(poses, beats),
            speed_at_beats: speed_at_beats(poses, beats),
            pfc: pfc(poses) * PFC_SCALE,
            planted_share: skate.planted_share,
            skating_ratio: skate.skating_ratio,
            bone_std_cm: bones.std_cm,
            bone_cv_percent: bones.cv_percent,
            jerk_m_s3: jerk(poses),
        }
    }

    /// The mean of each measure over several dances (zeros for none).
    pub fn mean<'a>(all: impl IntoIterator<Item = &'a MotionQuality>) -> MotionQuality {
        let all: Vec<&MotionQuality> = all.into_iter().collect();
        let n = all.len().max(1) as f64;
        let m = |f: fn(&MotionQuality) -> f64| all.iter().map(|q| f(q)).sum::<f64>() / n;
        MotionQuality {
            joint_speed_cm_s: m(|q| q.joint_speed_cm_s),
            kinematic_beats_per_min: m(|q| q.kinematic_beats_per_min),
            bas_bailando: m(|q| q.bas_bailando),
            bas_fact: m(|q| q.bas_fact),
            speed_at_beats: m(|q| q.speed_at_beats),
            pfc: m(|q| q.pfc),
            planted_share: m(|q| q.planted_share),
            skating_ratio: m(|q| q.skating_ratio),
            bone_std_cm: m(|q| q.bone_std_cm),
            bone_cv_percent: m(|q| q.bone_cv_percent),
            jerk_m_s3: m(|q| q.jerk_m_s3),
        }
    }
}

/// The dances' speed around the music beats ([`beat_profile`]), averaged
/// over the songs.
#[derive(Clone, Debug, Serialize)]
pub struct BeatProfile {
    /// Frames from the beat, from −[`PROFILE_RADIUS`] to +[`PROFILE_RADIUS`].
    pub offsets: Vec<isize>,
    /// Speed over the mean speed, generated dances.
    pub generated: Vec<f64>,
    /// The same, real dances.
    pub real: Vec<f64>,
}

/// One validation song.
#[derive(Clone, Debug, Serialize)]
pub struct SongQuality {
    /// Sequence name.
    pub name: String,
    /// Style name.
    pub style: String,
    /// Frames compared (the real dance's, 25 fps).
    pub frames: usize,
    /// Music beats per minute over those frames.
    pub music_beats_per_min: f64,
    /// The paper's Eq. 10 per frame, generated against real (cm).
    pub eq10_cm: f64,
    /// Eq. 10 per frame of the training mean pose held still (cm).
    pub mean_pose_cm: f64,
    /// Eq. 10 per frame of the real dance half the song later (cm).
    pub out_of_step_cm: f64,
    /// The generated dance's measures.
    pub generated: MotionQuality,
    /// The real dance's measures.
    pub real: MotionQuality,
}

/// A distance or diversity for the generated and the real set.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Pair {
    /// Of the generated dances (`None` with fewer than two clips).
    pub generated: Option<f64>,
    /// Of the real dances to the same songs.
    pub real: Option<f64>,
}

/// Feature distributions of 10 s clips against the training dances.
#[derive(Clone, Debug, Serialize)]
pub struct Distribution {
    /// Clip length (s).
    pub clip_seconds: f64,
    /// Clips of the reference set (the real training dances).
    pub reference_clips: usize,
    /// Clips of the generated dances (and as many of the real ones).
    pub clips: usize,
    /// The body lengths the geometric thresholds scale with (cm), measured
    /// on the reference set.
    pub scale_cm: [f64; 3],
    /// FID_k: Fréchet distance of the kinetic features to the reference.
    pub fid_k: Pair,
    /// FID_g: Fréchet distance of the geometric features to the reference.
    pub fid_g: Pair,
    /// Div_k: mean pairwise distance of the normalised kinetic features.
    pub div_k: Pair,
    /// Div_g: mean pairwise distance of the normalised geometric features.
    pub div_g: Pair,
    /// Div_k and Div_g of the reference set itself.
    pub reference_div: [f64; 2],
}

/// One song's row of the matching experiment.
#[derive(Clone, Debug, Serialize)]
pub struct MatchRow {
    /// The validation song.
    pub name: String,
    /// Other songs of its style it was compared with.
    pub others: usize,
    /// How many of them the dance generated for the song beats (higher BAS
    /// on the song's beats than the other song's generated dance).
    pub generated_wins: usize,
    /// The same for the real dances.
    pub real_wins: usize,
}

/// Kinematic beats per minute of a dance.
fn beat_rate(poses: &[Pose]) -> f64 {
    let minutes = poses.len() as f64 / crate::features::FPS / 60.0;
    kinematic_beats(poses).len() as f64 / minutes.max(1e-9)
}

/// The paper's matching experiment, by Bailando's BAS: is a song's own dance
/// better aligned with it than a dance made for another song of its style?
#[derive(Clone, Debug, Serialize)]
pub struct Matching {
    /// Song pairs compared.
    pub pairs: usize,
    /// Share of pairs the generated own dance wins (a tie loses).
    pub generated_share: f64,
    /// Share of pairs the real own dance wins.
    pub real_share: f64,
    /// Kinematic beats per minute of the generated own dances, over the
    /// pairs' common lengths (BAS grows with the number of kinematic beats).
    pub generated_own_beats_per_min: f64,
    /// The same for the generated dances of the other songs.
    pub generated_other_beats_per_min: f64,
    /// Per validation song.
    pub songs: Vec<MatchRow>,
}

/// The speed envelopes of one song for the plots (not in the JSON).
#[derive(Clone, Debug)]
pub struct Curve {
    /// Sequence name.
    pub name: String,
    /// Bailando's smoothed mean joint speed of the generated dance (cm/s).
    pub generated: Vec<f64>,
    /// The same for the real dance.
    pub real: Vec<f64>,
    /// Music beats (frames of the dance).
    pub beats: Vec<usize>,
}

/// The whole evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Which model danced.
    pub model: String,
    /// The seed of every generated dance.
    pub seed: u64,
    /// Per validation song.
    pub songs: Vec<SongQuality>,
    /// Eq. 10 per frame over all songs' frames (cm).
    pub eq10_cm: f64,
    /// The mean pose's Eq. 10 over all songs' frames (cm).
    pub mean_pose_cm: f64,
    /// The real dances' Eq. 10 half the song later, over all songs' frames
    /// (cm).
    pub out_of_step_cm: f64,
    /// Means over the songs, generated.
    pub generated: MotionQuality,
    /// Means over the songs, real.
    pub real: MotionQuality,
    /// Speed around the beats.
    pub beat_profile: BeatProfile,
    /// FID and diversity.
    pub distribution: Distribution,
    /// The matching experiment.
    pub matching: Matching,
    /// Speed curves for the plots.
    #[serde(skip)]
    pub curves: Vec<Curve>,
}

/// A dataset song ready to evaluate: the model input, the real dance, where
/// it starts in the room and the music beats.
struct Prepared {
    song: DatasetSong,
    start: Start,
    /// Music beats as frames of the dance (from the dance's first frame).
    beats: Vec<usize>,
    real: Vec<Pose>,
}

impl Prepared {
    fn new(seq: &Sequence) -> anyhow::Result<Prepared> {
        let song = DatasetSong::prepare(seq)?;
        let start = MotionFeatures::new(seq, Some(spur::THRESHOLD_CM)).start;
        let n = song.targets.len();
        let beats = (song.start..song.start + n)
            .filter(|&t| song.input.control[t * CONTROL_DIMS + BEAT_ONSET] == 1.0)
            .map(|t| t - song.start)
            .collect();
        let real = world_joints(&song.targets, start);
        Ok(Prepared {
            song,
            start,
            beats,
            real,
        })
    }

    /// The model's dance of this song over the real dance's frames: target
    /// frames and world joints.
    fn generate(&self, model: &ModelFile, seed: u64) -> (Vec<Target>, Vec<Pose>) {
        let all = dance(
            &model.network,
            &model.header,
            &self.song.input,
            seed,
            &crate::model::device(),
        );
        let n = self.song.targets.len();
        let targets = all[self.song.start..self.song.start + n].to_vec();
        let poses = world_joints(&targets, self.start);
        (targets, poses)
    }
}

/// Real world joints of a training sequence (spurs removed, as the model
/// learns them).
fn real_poses(seq: &Sequence) -> Vec<Pose> {
    let features = MotionFeatures::new(seq, Some(spur::THRESHOLD_CM));
    world_joints(&features.targets(), features.start)
}

/// Evaluates a model on the validation songs of the dataset in `dir`: each
/// song danced with `seed`, scored next to its real dance. `model_label`
/// names the model in the report; `progress` hears what is being done.
pub fn evaluate(
    dir: &Path,
    model: &ModelFile,
    model_label: &str,
    seed: u64,
    progress: &mut dyn FnMut(&str),
) -> anyhow::Result<Evaluation> {
    progress("loading the dataset");
    let sequences = load_all(dir)?;
    let by_name: HashMap<&str, &Sequence> =
        sequences.iter().map(|s| (s.name.as_str(), s)).collect();
    let mut validation = Vec::new();
    for name in VALIDATION {
        let seq = by_name.get(name).with_context(|| {
            format!(
                "validation sequence {name} is missing from the dataset folder {}",
                dir.display()
            )
        })?;
        if model.header.dances(seq.style) {
            validation.push(*seq);
        }
    }
    anyhow::ensure!(
        !validation.is_empty(),
        "the model dances none of the validation songs' styles (it knows {})",
        model.header.styles.join(", ")
    );

    let mut prepared: HashMap<String, Prepared> = HashMap::new();
    for seq in &validation {
        progress(&format!("analysing {}", seq.name));
        prepared.insert(seq.name.clone(), Prepared::new(seq)?);
    }
    let songs: Vec<DatasetSong> = validation
        .iter()
        .map(|s| prepared[&s.name].song.clone())
        .collect();
    progress("Eq. 10 on the validation songs");
    let report = validate(&model.network, &model.header, &songs, seed);

    let mut rows = Vec::new();
    let mut curves = Vec::new();
    let mut generated_poses: HashMap<String, Vec<Pose>> = HashMap::new();
    let width = 2 * PROFILE_RADIUS + 1;
    let (mut profile_generated, mut profile_real) = (vec![0.0; width], vec![0.0; width]);
    for (seq, score) in validation.iter().zip(&report.songs) {
        progress(&format!("dancing {}", seq.name));
        let p = &prepared[&seq.name];
        let (targets, poses) = p.generate(model, seed);
        let frames = p.real.len();
        rows.push(SongQuality {
            name: seq.name.clone(),
            style: seq.style.name().to_string(),
            frames,
            music_beats_per_min: p.beats.len() as f64 * crate::features::FPS * 60.0
                / frames.max(1) as f64,
            eq10_cm: score.metric_cm,
            mean_pose_cm: score.mean_pose_cm,
            out_of_step_cm: score.out_of_step_cm,
            generated: MotionQuality::of(&targets, &poses, &p.beats),
            real: MotionQuality::of(&p.song.targets, &p.real, &p.beats),
        });
        let add = |sum: &mut [f64], poses: &[Pose]| {
            for (s, v) in sum
                .iter_mut()
                .zip(beat_profile(poses, &p.beats, PROFILE_RADIUS))
            {
                *s += v / validation.len() as f64;
            }
        };
        add(&mut profile_generated, &poses);
        add(&mut profile_real, &p.real);
        curves.push(Curve {
            name: seq.name.clone(),
            generated: gaussian_smooth(&mean_joint_speed(&poses), SMOOTH_FRAMES),
            real: gaussian_smooth(&mean_joint_speed(&p.real), SMOOTH_FRAMES),
            beats: p.beats.clone(),
        });
        generated_poses.insert(seq.name.clone(), poses);
    }

    progress("feature distributions");
    let reference: Vec<Vec<Pose>> = sequences
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Train && model.header.dances(s.style))
        .map(real_poses)
        .collect();
    let real: Vec<&[Pose]> = validation
        .iter()
        .map(|s| prepared[&s.name].real.as_slice())
        .collect();
    let generated: Vec<&[Pose]> = validation
        .iter()
        .map(|s| generated_poses[&s.name].as_slice())
        .collect();
    let distribution = distribution(&reference, &real, &generated);

    let matching = matching(
        &sequences,
        &validation,
        &mut prepared,
        &generated_poses,
        model,
        seed,
        progress,
    )?;

    let summary = |f: fn(&SongQuality) -> &MotionQuality| MotionQuality::mean(rows.iter().map(f));
    Ok(Evaluation {
        model: model_label.to_string(),
        seed,
        eq10_cm: report.metric_cm(),
        mean_pose_cm: report.mean_pose_cm(),
        out_of_step_cm: report.out_of_step_cm(),
        generated: summary(|r| &r.generated),
        real: summary(|r| &r.real),
        beat_profile: BeatProfile {
            offsets: (-(PROFILE_RADIUS as isize)..=PROFILE_RADIUS as isize).collect(),
            generated: profile_generated,
            real: profile_real,
        },
        songs: rows,
        distribution,
        matching,
        curves,
    })
}

/// FID and diversity of the generated and the real validation dances
/// against the reference dances, all cut into [`CLIP_FRAMES`] clips.
fn distribution(reference: &[Vec<Pose>], real: &[&[Pose]], generated: &[&[Pose]]) -> Distribution {
    let scale = Scale::measure(reference.iter().map(Vec::as_slice));
    let features = |motions: &mut dyn Iterator<Item = &[Pose]>| {
        let mut kinetic = Vec::new();
        let mut geometric = Vec::new();
        for motion in motions {
            let floor = floor(motion);
            for clip in clips(motion, CLIP_FRAMES) {
                kinetic.push(kinetic_features(clip));
                geometric.push(geometric_features(clip, &scale, floor));
            }
        }
        (kinetic, geometric)
    };
    let (ref_k, ref_g) = features(&mut reference.iter().map(Vec::as_slice));
    let (real_k, real_g) = features(&mut real.iter().copied());
    let (gen_k, gen_g) = features(&mut generated.iter().copied());
    let (norm_k, norm_g) = (Normaliser::new(&ref_k), Normaliser::new(&ref_g));
    let (ref_k, real_k, gen_k) = (
        norm_k.apply(&ref_k),
        norm_k.apply(&real_k),
        norm_k.apply(&gen_k),
    );
    let (ref_g, real_g, gen_g) = (
        norm_g.apply(&ref_g),
        norm_g.apply(&real_g),
        norm_g.apply(&gen_g),
    );
    let fid = |made: &[Vec<f64>], real: &[Vec<f64>], reference: &[Vec<f64>]| Pair {
        generated: frechet_distance(made, reference),
        real: frechet_distance(real, reference),
    };
    let div = |made: &[Vec<f64>], real: &[Vec<f64>]| Pair {
        generated: (made.len() >= 2).then(|| diversity(made)),
        real: (real.len() >= 2).then(|| diversity(real)),
    };
    Distribution {
        clip_seconds: CLIP_FRAMES as f64 / crate::features::FPS,
        reference_clips: ref_k.len(),
        clips: gen_k.len(),
        scale_cm: [scale.humerus, scale.shoulders, scale.hips],
        fid_k: fid(&gen_k, &real_k, &ref_k),
        fid_g: fid(&gen_g, &real_g, &ref_g),
        div_k: div(&gen_k, &real_k),
        div_g: div(&gen_g, &real_g),
        reference_div: [diversity(&ref_k), diversity(&ref_g)],
    }
}

/// The matching experiment: each validation song's own dance (generated,
/// and real) against the dance of every other dataset song of its style, by
/// Bailando's BAS on the validation song's beats over their common length.
fn matching(
    sequences: &[Sequence],
    validation: &[&Sequence],
    prepared: &mut HashMap<String, Prepared>,
    generated: &HashMap<String, Vec<Pose>>,
    model: &ModelFile,
    seed: u64,
    progress: &mut dyn FnMut(&str),
) -> anyhow::Result<Matching> {
    let mut others_generated: HashMap<String, Vec<Pose>> = generated.clone();
    let mut rows = Vec::new();
    let (mut own_rate, mut other_rate) = (0.0, 0.0);
    for seq in validation {
        let others: Vec<&Sequence> = sequences
            .iter()
            .filter(|o| o.style == seq.style && o.name != seq.name)
            .collect();
        for o in &others {
            if !prepared.contains_key(&o.name) {
                progress(&format!("analysing {} (matching)", o.name));
                prepared.insert(o.name.clone(), Prepared::new(o)?);
            }
            if !others_generated.contains_key(&o.name) {
                let (_, poses) = prepared[&o.name].generate(model, seed);
                others_generated.insert(o.name.clone(), poses);
            }
        }
        let own = &prepared[&seq.name];
        let own_generated = &others_generated[&seq.name];
        let mut row = MatchRow {
            name: seq.name.clone(),
            others: others.len(),
            generated_wins: 0,
            real_wins: 0,
        };
        for o in &others {
            let other = &prepared[&o.name];
            let other_generated = &others_generated[&o.name];
            let n = own.real.len().min(other.real.len());
            let beats: Vec<usize> = own.beats.iter().copied().filter(|&b| b < n).collect();
            own_rate += beat_rate(&own_generated[..n]);
            other_rate += beat_rate(&other_generated[..n]);
            if bas_bailando(&own_generated[..n], &beats)
                > bas_bailando(&other_generated[..n], &beats)
            {
                row.generated_wins += 1;
            }
            if bas_bailando(&own.real[..n], &beats) > bas_bailando(&other.real[..n], &beats) {
                row.real_wins += 1;
            }
        }
        rows.push(row);
    }
    let pairs: usize = rows.iter().map(|r| r.others).sum();
    let share = |wins: usize| {
        if pairs == 0 {
            0.0
        } else {
            wins as f64 / pairs as f64
        }
    };
    Ok(Matching {
        pairs,
        generated_share: share(rows.iter().map(|r| r.generated_wins).sum()),
        real_share: share(rows.iter().map(|r| r.real_wins).sum()),
        generated_own_beats_per_min: own_rate / pairs.max(1) as f64,
        generated_other_beats_per_min: other_rate / pairs.max(1) as f64,
        songs: rows,
    })
}
