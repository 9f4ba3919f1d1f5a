//! The evaluation on the dataset's validation songs: every metric of
//! [`super`] for each way of dancing ([`Method`]: the model's own dance, or
//! a choreography composed from the unit library) next to the real dance on
//! the same songs, the distribution distances to the training dances, and
//! the paper's matching experiment: the runner. The measures of one dance
//! are [`super::quality`]'s, the types of what it finds
//! [`super::results`]'.

use std::collections::HashMap;
use std::path::Path;

use crate::choreo::{self, Library, LibraryError, Settings, Song};
use crate::features::{SongError, analyze_file};
use crate::hearing::bars::Bars;
use crate::model::ModelFile;
use crate::model::config::CONTROL_DIMS;
use crate::model::dataset_song::DatasetSong;
use crate::model::infer::{code, dance};
use crate::model::metric::metric_per_frame;
use crate::model::song::{BEAT_ONSET, SongInput};
use crate::motion::root::Start;
use crate::motion::split::VALIDATION;
use crate::motion::target::{Target, captured_joints, world_joints};
use crate::motion::{DatasetError, Part, Sequence, Style, load_all};
use crate::retarget::RetargetError;

use super::ablation::CHOREO;
use super::foot_lock::Exported;
use super::quality::{MotionQuality, beat_rate};
use super::real_or_generated::{
    CLIP_FRAMES as TEST_CLIP_FRAMES, Detection, DetectionError, HOP_FRAMES, SongClips, detect,
    random_halves,
};
use super::results::{
    Composition, Curve, Distribution, Evaluation, MethodSong, Sheet, SongQuality, Summary,
};
use crate::measure::beats::{
    SMOOTH_FRAMES, bas_bailando, beat_profile, gaussian_smooth, mean_joint_speed,
};
use crate::measure::feet::floor;
use crate::measure::fid::{Normaliser, clips, diversity, frechet_distance, kinetic_features};
use crate::measure::geometric::{Scale, geometric_features};
use crate::measure::tells::Frames;
use crate::skeleton::Joints;

/// Length of the clips the feature distributions are made of: 10 s.
pub const CLIP_FRAMES: usize = 250;

/// Songs with a contact sheet (of the default engine's dance above the
/// real one), each of another style.
pub const SHEETS: usize = 3;

/// The white noise's standard deviation in the real-or-generated test's
/// control (m): 5 mm on every bone head, every frame.
pub const NOISE_M: f32 = 0.005;

/// Frames either side of a beat the beat profile spans.
pub const PROFILE_RADIUS: usize = 6;

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The dataset could not be read.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// A validation sequence is not in the dataset folder.
    #[error("validation sequence {name} is missing from the dataset folder {}", dir.display())]
    Missing {
        /// The sequence.
        name: String,
        /// The dataset folder.
        dir: std::path::PathBuf,
    },
    /// The model dances none of the validation songs' styles.
    #[error("the model dances none of the validation songs' styles (it knows {0})")]
    NoStyle(String),
    /// A dataset song could not be decoded or analysed.
    #[error("song of {name}: {source}")]
    Song {
        /// The sequence.
        name: String,
        /// What went wrong.
        source: SongError,
    },
    /// A choreography could not be made.
    #[error("choreographing {name}: {source}")]
    Choreography {
        /// The sequence.
        name: String,
        /// What went wrong.
        source: LibraryError,
    },
    /// The real-or-generated test could not run.
    #[error(transparent)]
    Detection(#[from] DetectionError),
    /// A dance could not be retargeted for the foot lock's measures.
    #[error("retargeting {dance}: {source}")]
    Retarget {
        /// Which dance, of which song.
        dance: String,
        /// What went wrong.
        source: RetargetError,
    },
}

/// A way of dancing the validation songs.
#[derive(Clone, Debug)]
pub struct Method<'a> {
    /// What the report calls it.
    pub name: String,
    /// The library and settings of a choreography, or `None` for the
    /// model's own dance.
    pub choreo: Option<(&'a Library, Settings)>,
}

impl<'a> Method<'a> {
    /// The model's own dance.
    pub fn model() -> Method<'a> {
        Method {
            name: "model".into(),
            choreo: None,
        }
    }

    /// A choreography from `library` with `settings`, named `name`.
    pub fn choreo(name: &str, library: &'a Library, settings: Settings) -> Method<'a> {
        Method {
            name: name.into(),
            choreo: Some((library, settings)),
        }
    }
}

/// A dataset song ready to evaluate: the model input, the real dance, where
/// it starts in the room, the music beats and bars, and the autoencoder's
/// code.
struct Prepared {
    name: String,
    style: Style,
    input: SongInput,
    /// Music frame of the dance's first frame.
    start: usize,
    /// The real dance (spurs removed), cut to the frames the song has.
    targets: Vec<Target>,
    room: Start,
    /// Music beats as frames of the dance (from the dance's first frame).
    beats: Vec<usize>,
    bars: Bars,
    code: Vec<f32>,
    /// The fingerprint of the model the code is of.
    model: u32,
    /// The model's own dance of the song (the choreographies' guide).
    guide: Vec<Target>,
    real: Vec<Joints>,
}

impl Prepared {
    fn new(seq: &Sequence, model: &ModelFile, seed: u64) -> Result<Prepared, EvalError> {
        let (_, analysis) = analyze_file(&seq.audio).map_err(|source| EvalError::Song {
            name: seq.name.clone(),
            source,
        })?;
        let slot = model
            .header
            .slot(seq.style)
            .ok_or_else(|| EvalError::NoStyle(model.header.styles.join(", ")))?;
        let song = DatasetSong::of(seq, &analysis, slot);
        let n = song.targets.len();
        // Bailando's beat alignment is over the music's beats as librosa
        // tracks them; the dances are made on the bars of the count.
        let beats = (song.start..song.start + n)
            .filter(|&t| song.input.control[t * CONTROL_DIMS + BEAT_ONSET] == 1.0)
            .map(|t| t - song.start)
            .collect();
        let heard = crate::hearing::metre::metre(&analysis);
        let count = crate::hearing::count::count(&analysis, heard, Some(seq.style));
        let real = world_joints(&song.targets, song.room);
        Ok(Prepared {
            name: song.name,
            style: song.style,
            bars: count.bars(&analysis, seq.beats_per_bar),
            code: code(&model.network, &model.header, &song.input).unwrap_or_default(),
            model: model.header.fingerprint(),
            guide: dance(&model.network, &model.header, &song.input, seed),
            input: song.input,
            start: song.start,
            targets: song.targets,
            room: song.room,
            beats,
            real,
        })
    }

    /// A method's dance of this song over the real dance's frames: target
    /// frames, world joints and, for a choreography, its runs.
    fn generate(&self, method: &Method<'_>, seed: u64) -> Result<Danced, EvalError> {
        let guide = &self.guide;
        let (all, runs) = match &method.choreo {
            None => (guide.to_vec(), Vec::new()),
            Some((library, settings)) => {
                // The music term compares the model's code only when the
                // library's units carry the same model's.
                let same_model = library.model == self.model;
                let song = Song {
                    bars: &self.bars,
                    input: &self.input,
                    guide,
                    code: if same_model { &self.code } else { &[] },
                };
                let c = choreo::choreograph(library, self.style, &song, seed, settings).map_err(
                    |source| EvalError::Choreography {
                        name: self.name.clone(),
                        source,
                    },
                )?;
                let runs = c.runs();
                (c.targets, runs)
            }
        };
        let n = self.targets.len();
        let targets = all[self.start.min(all.len())..(self.start + n).min(all.len())].to_vec();
        let poses = world_joints(&targets, self.room);
        Ok(Danced {
            targets,
            poses,
            runs,
        })
    }
}

/// A method's dance of a song.
struct Danced {
    /// Its target frames over the real dance's frames.
    targets: Vec<Target>,
    /// Its world joints.
    poses: Vec<Joints>,
    /// For a choreography, its runs ([`choreo::runs`]); empty otherwise.
    runs: Vec<usize>,
}

/// Evaluates ways of dancing on the validation songs of the dataset in
/// `dir`: each song danced by each method with `seed` (the choreographies
/// guided by `model`'s dance), scored next to its real dance. `model_label`
/// names the model in the report; `progress` hears what is being done.
pub fn evaluate(
    dir: &Path,
    model: &ModelFile,
    model_label: &str,
    methods: &[Method<'_>],
    seed: u64,
    progress: &mut dyn FnMut(&str),
) -> Result<Evaluation, EvalError> {
    progress("loading the dataset");
    let sequences = load_all(dir)?;
    let validation = validation_songs(dir, &sequences, model)?;
    let order = songs_to_dance(&validation, &sequences);
    let mut prepared: HashMap<String, Prepared> = HashMap::new();
    for seq in &order {
        progress(&format!("analysing {}", seq.name));
        prepared.insert(seq.name.clone(), Prepared::new(seq, model, seed)?);
    }
    let mut danced: Vec<HashMap<String, Danced>> = Vec::new();
    for method in methods {
        progress(&format!("dancing: {}", method.name));
        let mut own = HashMap::new();
        for seq in &order {
            own.insert(
                seq.name.clone(),
                prepared[&seq.name].generate(method, seed)?,
            );
        }
        danced.push(own);
    }
    let mut scores = Scores::new(model, methods.len(), validation.len());
    for seq in &validation {
        scores.add(methods, &prepared[&seq.name], &danced)?;
    }

    progress("feature distributions");
    let reference: Vec<Vec<Joints>> = sequences
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Train && model.header.dances(s.style))
        .map(captured_joints)
        .collect();
    let mut sets: Vec<Vec<&[Joints]>> = danced
        .iter()
        .map(|own| {
            let poses = |s: &&Sequence| own[&s.name].poses.as_slice();
            validation.iter().map(poses).collect()
        })
        .collect();
    sets.push(
        validation
            .iter()
            .map(|s| prepared[&s.name].real.as_slice())
            .collect(),
    );
    let (distribution, distances) = distribution(&reference, &sets);

    progress("matching");
    let matching = matching(&validation, &order, &prepared, &danced, &mut scores.rows);
    progress("real or generated");
    scores.summarise(
        model_label,
        seed,
        methods,
        &distances,
        distribution,
        matching,
    )
}

/// The validation songs of the styles the model dances, in the split's
/// order.
fn validation_songs<'s>(
    dir: &Path,
    sequences: &'s [Sequence],
    model: &ModelFile,
) -> Result<Vec<&'s Sequence>, EvalError> {
    let by_name: HashMap<&str, &Sequence> =
        sequences.iter().map(|s| (s.name.as_str(), s)).collect();
    let mut validation = Vec::new();
    for name in VALIDATION {
        let seq = by_name.get(name).ok_or_else(|| EvalError::Missing {
            name: name.to_string(),
            dir: dir.to_path_buf(),
        })?;
        if model.header.dances(seq.style) {
            validation.push(*seq);
        }
    }
    if validation.is_empty() {
        return Err(EvalError::NoStyle(model.header.styles.join(", ")));
    }
    Ok(validation)
}

/// Every song the evaluation dances: the validation songs and, for the
/// matching experiment, every other song of their styles.
fn songs_to_dance<'s>(validation: &[&'s Sequence], sequences: &'s [Sequence]) -> Vec<&'s Sequence> {
    let mut order: Vec<&Sequence> = validation.to_vec();
    for seq in sequences {
        if validation.iter().any(|v| v.style == seq.style)
            && !order.iter().any(|o| o.name == seq.name)
        {
            order.push(seq);
        }
    }
    order
}

/// The per-song scores as they are gathered, song by song, with the sums
/// the pooled figures are made of.
struct Scores {
    rows: Vec<SongQuality>,
    curves: Vec<Curve>,
    /// Beat profiles, per method then the real dances.
    profiles: Vec<Vec<f64>>,
    /// Eq. 10 per method, summed over frames (cm).
    eq10_sums: Vec<f64>,
    mean_pose_sum: f64,
    out_of_step_sum: f64,
    frames: usize,
    /// How many validation songs the profiles average over.
    songs: usize,
    /// The model's training mean pose, held still: Eq. 10's baseline.
    mean_pose: Target,
    /// Per method, each song's clips of the exported armature, for the
    /// real-or-generated test.
    generated: Vec<Vec<Vec<Vec<f64>>>>,
    /// Each song's real clips, clean and with white noise.
    real_clips: Vec<RealClips>,
    /// The contact sheets, and the styles they are of.
    sheets: Vec<Sheet>,
    sheet_styles: Vec<Style>,
}

impl Scores {
    fn new(model: &ModelFile, methods: usize, songs: usize) -> Scores {
        let mut mean_pose = [0.0f32; crate::motion::target::DIMS];
        for (m, v) in mean_pose.iter_mut().zip(&model.header.stats.mean) {
            *m = *v;
        }
        Scores {
            mean_pose,
            rows: Vec::new(),
            curves: Vec::new(),
            profiles: vec![vec![0.0; 2 * PROFILE_RADIUS + 1]; methods + 1],
            eq10_sums: vec![0.0; methods],
            mean_pose_sum: 0.0,
            out_of_step_sum: 0.0,
            frames: 0,
            songs,
            generated: vec![Vec::new(); methods],
            real_clips: Vec::new(),
            sheets: Vec::new(),
            sheet_styles: Vec::new(),
        }
    }

    /// Whether the song gets a contact sheet: the first song of each style,
    /// up to [`SHEETS`].
    fn sheet_wanted(&self, p: &Prepared) -> bool {
        self.sheets.len() < SHEETS && !self.sheet_styles.contains(&p.style)
    }

    /// Scores one validation song: its real dance and each method's.
    fn add(
        &mut self,
        methods: &[Method<'_>],
        p: &Prepared,
        danced: &[HashMap<String, Danced>],
    ) -> Result<(), EvalError> {
        let n = p.targets.len();
        let mut later = p.targets.clone();
        later.rotate_left(n / 2);
        let mean_pose_cm = metric_per_frame(&vec![self.mean_pose; n], &p.targets);
        let out_of_step_cm = metric_per_frame(&later, &p.targets);
        self.mean_pose_sum += mean_pose_cm * n as f64;
        self.out_of_step_sum += out_of_step_cm * n as f64;
        self.frames += n;
        let mut method_rows = Vec::new();
        let mut method_curves = Vec::new();
        let mut sheet = None;
        for (m, own) in danced.iter().enumerate() {
            let d = &own[&p.name];
            let eq10_cm = metric_per_frame(&d.targets, &p.targets);
            self.eq10_sums[m] += eq10_cm * n as f64;
            add_profile(&mut self.profiles[m], &d.poses, &p.beats, self.songs);
            method_curves.push(gaussian_smooth(&mean_joint_speed(&d.poses), SMOOTH_FRAMES));
            let exported = Exported::of_joints(&d.poses).map_err(|source| EvalError::Retarget {
                dance: format!("{}'s dance of {}", methods[m].name, p.name),
                source,
            })?;
            let quality = MotionQuality::of(&d.targets, &d.poses, &exported, &p.beats, p.style);
            let heads = exported.heads();
            if methods[m].name == CHOREO && self.sheet_wanted(p) {
                sheet = Some((methods[m].name.clone(), heads.clone()));
            }
            self.generated[m].push(clips_of(heads));
            method_rows.push(MethodSong {
                eq10_cm,
                quality,
                runs: d.runs.clone(),
                matching_wins: 0,
            });
        }
        add_profile(
            &mut self.profiles[methods.len()],
            &p.real,
            &p.beats,
            self.songs,
        );
        self.curves.push(Curve {
            name: p.name.clone(),
            real: gaussian_smooth(&mean_joint_speed(&p.real), SMOOTH_FRAMES),
            methods: method_curves,
            beats: p.beats.clone(),
        });
        let exported = Exported::of_joints(&p.real).map_err(|source| EvalError::Retarget {
            dance: format!("the real dance of {}", p.name),
            source,
        })?;
        let real = MotionQuality::of(&p.targets, &p.real, &exported, &p.beats, p.style);
        let heads = exported.heads();
        if let Some((method, generated)) = sheet {
            self.sheets.push(Sheet {
                name: p.name.clone(),
                method,
                generated,
                real: heads.clone(),
            });
            self.sheet_styles.push(p.style);
        }
        let noise_seed = self.real_clips.len() as u64;
        self.real_clips.push(RealClips {
            name: p.name.clone(),
            clean: clips_of(heads.clone()),
            noisy: clips_of(with_white_noise(heads, noise_seed)),
        });
        self.rows.push(SongQuality {
            name: p.name.clone(),
            style: p.style.name().to_string(),
            frames: n,
            music_beats_per_min: p.beats.len() as f64 * crate::features::FPS * 60.0
                / n.max(1) as f64,
            mean_pose_cm,
            out_of_step_cm,
            real,
            matching_others: 0,
            real_matching_wins: 0,
            methods: method_rows,
        });
        Ok(())
    }

    /// The evaluation: each method's pooled figures, then the real dances'.
    fn summarise(
        self,
        model_label: &str,
        seed: u64,
        methods: &[Method<'_>],
        distances: &[Distances],
        distribution: Distribution,
        matching: MatchingTotals,
    ) -> Result<Evaluation, EvalError> {
        let frames = self.frames.max(1) as f64;
        let labelled = |generated: &[Vec<Vec<f64>>]| -> Vec<SongClips> {
            self.real_clips
                .iter()
                .zip(generated)
                .map(|(r, g)| SongClips {
                    name: r.name.clone(),
                    real: r.clean.clone(),
                    generated: g.clone(),
                    noisy: r.noisy.clone(),
                })
                .collect()
        };
        let mut detections = Vec::new();
        for generated in &self.generated {
            detections.push(detect(&labelled(generated), seed)?);
        }
        let real_only: Vec<SongClips> = self
            .real_clips
            .iter()
            .map(|r| SongClips {
                name: r.name.clone(),
                real: r.clean.clone(),
                ..SongClips::default()
            })
            .collect();
        let halves = Some(random_halves(&real_only, seed)?);
        let summary = |name: &str,
                       k: usize,
                       eq10: f64,
                       composition: Option<Composition>,
                       detection: Option<Detection>| {
            let quality = MotionQuality::mean(self.rows.iter().map(|r| {
                if k < methods.len() {
                    &r.methods[k].quality
                } else {
                    &r.real
                }
            }));
            let d = &distances[k];
            let m = &matching.shares[k];
            Summary {
                name: name.to_string(),
                eq10_cm: eq10,
                quality,
                fid_k: d.fid_k,
                fid_g: d.fid_g,
                div_k: d.div_k,
                div_g: d.div_g,
                matching_share: m.share,
                matching_own_beats_per_min: m.own_beats_per_min,
                matching_other_beats_per_min: m.other_beats_per_min,
                beat_profile: self.profiles[k].clone(),
                composition,
                detection,
            }
        };
        let method_summaries = methods
            .iter()
            .enumerate()
            .map(|(k, method)| {
                let composition = method.choreo.as_ref().map(|_| {
                    let runs: Vec<usize> = self
                        .rows
                        .iter()
                        .flat_map(|r| r.methods[k].runs.iter().copied())
                        .collect();
                    Composition::of(&runs)
                });
                let detection = Some(detections[k].clone());
                summary(
                    &method.name,
                    k,
                    self.eq10_sums[k] / frames,
                    composition,
                    detection,
                )
            })
            .collect();
        let real = summary("real", methods.len(), 0.0, None, halves);
        Ok(Evaluation {
            model: model_label.to_string(),
            seed,
            methods: method_summaries,
            real,
            mean_pose_cm: self.mean_pose_sum / frames,
            out_of_step_cm: self.out_of_step_sum / frames,
            profile_offsets: (-(PROFILE_RADIUS as isize)..=PROFILE_RADIUS as isize).collect(),
            distribution,
            matching_pairs: matching.pairs,
            songs: self.rows,
            curves: self.curves,
            sheets: self.sheets,
        })
    }
}

/// A song's real clips for the real-or-generated test.
struct RealClips {
    name: String,
    clean: Vec<Vec<f64>>,
    noisy: Vec<Vec<f64>>,
}

/// The real-or-generated test's clips of a dance's exported bone heads.
fn clips_of(heads: Vec<crate::measure::tells::Heads>) -> Vec<Vec<f64>> {
    Frames::new(heads, crate::features::FPS as f32).clips(TEST_CLIP_FRAMES, HOP_FRAMES)
}

/// Bone heads with white noise of [`NOISE_M`] added to every coordinate of
/// every frame (seeded `seed`): the control a test of realism must call
/// generated more often than the clean dance.
fn with_white_noise(
    mut heads: Vec<crate::measure::tells::Heads>,
    seed: u64,
) -> Vec<crate::measure::tells::Heads> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let normal = Normal::new(0.0f32, NOISE_M).expect("a positive spread");
    for frame in &mut heads {
        for head in frame.iter_mut() {
            *head += glam::Vec3::new(
                normal.sample(&mut rng),
                normal.sample(&mut rng),
                normal.sample(&mut rng),
            );
        }
    }
    heads
}

/// Adds a dance's beat profile, over `songs`, to `sum`.
fn add_profile(sum: &mut [f64], poses: &[Joints], beats: &[usize], songs: usize) {
    for (s, v) in sum
        .iter_mut()
        .zip(beat_profile(poses, beats, PROFILE_RADIUS))
    {
        *s += v / songs as f64;
    }
}

/// One set of dances' distances from the reference dances, and its spread
/// (`None` where there are too few clips).
struct Distances {
    fid_k: Option<f64>,
    fid_g: Option<f64>,
    div_k: Option<f64>,
    div_g: Option<f64>,
}

/// FID_k, FID_g, Div_k and Div_g of each set of validation dances against
/// the reference dances, all cut into [`CLIP_FRAMES`] clips.
fn distribution(
    reference: &[Vec<Joints>],
    sets: &[Vec<&[Joints]>],
) -> (Distribution, Vec<Distances>) {
    let scale = Scale::measure(reference.iter().map(Vec::as_slice));
    let features = |motions: &mut dyn Iterator<Item = &[Joints]>| {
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
    let (norm_k, norm_g) = (Normaliser::new(&ref_k), Normaliser::new(&ref_g));
    let (ref_k, ref_g) = (norm_k.apply(&ref_k), norm_g.apply(&ref_g));
    let mut clips_per_set = 0;
    let distances = sets
        .iter()
        .map(|set| {
            let (k, g) = features(&mut set.iter().copied());
            clips_per_set = k.len();
            let (k, g) = (norm_k.apply(&k), norm_g.apply(&g));
            Distances {
                fid_k: frechet_distance(&k, &ref_k),
                fid_g: frechet_distance(&g, &ref_g),
                div_k: (k.len() >= 2).then(|| diversity(&k)),
                div_g: (g.len() >= 2).then(|| diversity(&g)),
            }
        })
        .collect();
    (
        Distribution {
            clip_seconds: CLIP_FRAMES as f64 / crate::features::FPS,
            reference_clips: ref_k.len(),
            clips: clips_per_set,
            scale_cm: [scale.humerus, scale.shoulders, scale.hips],
            reference_div: [diversity(&ref_k), diversity(&ref_g)],
        },
        distances,
    )
}

/// The matching experiment's totals: pairs, and per method then the real
/// dances, its share.
struct MatchingTotals {
    pairs: usize,
    shares: Vec<MatchingShare>,
}

/// How one set of dances did in the matching experiment.
struct MatchingShare {
    /// Share of the pairs the own dance wins.
    share: f64,
    /// Kinematic beats a minute of the own dances.
    own_beats_per_min: f64,
    /// The same of the other songs' dances.
    other_beats_per_min: f64,
}

/// The matching experiment: each validation song's own dance (by each
/// method, and the real one) against the dance of every other dataset song
/// of its style, by Bailando's BAS on the validation song's beats over
/// their common length. Fills the rows' win counts.
fn matching(
    validation: &[&Sequence],
    order: &[&Sequence],
    prepared: &HashMap<String, Prepared>,
    danced: &[HashMap<String, Danced>],
    rows: &mut [SongQuality],
) -> MatchingTotals {
    let sets = danced.len() + 1;
    let poses = |k: usize, name: &str| -> &[Joints] {
        if k < danced.len() {
            &danced[k][name].poses
        } else {
            &prepared[name].real
        }
    };
    let mut wins = vec![0usize; sets];
    let mut own_rate = vec![0.0; sets];
    let mut other_rate = vec![0.0; sets];
    let mut pairs = 0;
    for (seq, row) in validation.iter().zip(rows.iter_mut()) {
        let others: Vec<&&Sequence> = order
            .iter()
            .filter(|o| o.style == seq.style && o.name != seq.name)
            .collect();
        row.matching_others = others.len();
        let own = &prepared[&seq.name];
        for o in &others {
            pairs += 1;
            let n = own.real.len().min(prepared[&o.name].real.len());
            let beats: Vec<usize> = own.beats.iter().copied().filter(|&b| b < n).collect();
            for k in 0..sets {
                let (mine, theirs) = (&poses(k, &seq.name)[..n], &poses(k, &o.name)[..n]);
                own_rate[k] += beat_rate(mine);
                other_rate[k] += beat_rate(theirs);
                if bas_bailando(mine, &beats) > bas_bailando(theirs, &beats) {
                    wins[k] += 1;
                    if k < danced.len() {
                        row.methods[k].matching_wins += 1;
                    } else {
                        row.real_matching_wins += 1;
                    }
                }
            }
        }
    }
    let p = pairs.max(1) as f64;
    MatchingTotals {
        pairs,
        shares: (0..sets)
            .map(|k| MatchingShare {
                share: if pairs == 0 { 0.0 } else { wins[k] as f64 / p },
                own_beats_per_min: own_rate[k] / p,
                other_beats_per_min: other_rate[k] / p,
            })
            .collect(),
    }
}
