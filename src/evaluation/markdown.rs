//! The evaluation as a Markdown report: a summary table (each method next
//! to real), a table per song, the figures, the judged rows across seeds
//! when it ran at several, what the numbers say, and the definitions with
//! the thresholds in force.

use std::fmt::Write;

use super::ablation::CHOREO;
use super::evaluate::CLIP_FRAMES;
use super::foot_lock::FootLockQuality;
use super::quality::{MotionQuality, PFC_SCALE};
use super::results::{Evaluation, Summary};
use super::seeds::{AtSeeds, Seeds};
use crate::measure::beats::{FACT_ORDER, SIGMA_SECONDS, SMOOTH_FRAMES};
use crate::measure::feet::{
    FLOOR_QUANTILE, LODGE_ANKLE_CM, LODGE_SLIDE_CM, LODGE_TOE_CM, PLANTED_CM, SKATE_CM_S,
};
use crate::measure::fid::KINETIC_WINDOW;
use crate::measure::timing::{LOW_SHARE, LOW_WINDOW_SECONDS};
use crate::retarget::contact::FLOOR_WINDOW_S;

/// Where the figures are, relative to the report.
#[derive(Clone, Debug)]
pub struct Figures {
    /// Per-song bars of Bailando's BAS.
    pub bas: String,
    /// Per-song bars of the joint speed.
    pub speed: String,
    /// Per song: its name and its speed-over-time figure.
    pub curves: Vec<(String, String)>,
    /// Seconds the speed-over-time figures show.
    pub curve_seconds: f64,
    /// Per song with one: its name and its contact sheet.
    pub sheets: Vec<(String, String)>,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "n/a".to_string(),
    }
}

/// One row of the summary: a name, a value per set (methods then real),
/// and what is better.
type Row = (String, Vec<String>, String);

/// A per-dance measure of the summary: its name, how to read it off, its
/// digits and what is better.
type Measure = (&'static str, fn(&MotionQuality) -> f64, usize, &'static str);

/// The summary rows, each with a value per method and then the real dances.
fn summary_rows(eval: &Evaluation) -> Vec<Row> {
    let sets: Vec<&Summary> = eval.methods.iter().chain([&eval.real]).collect();
    let mut rows: Vec<Row> = Vec::new();
    let each =
        |f: &dyn Fn(&Summary) -> String| -> Vec<String> { sets.iter().map(|s| f(s)).collect() };
    rows.push((
        "Eq. 10 per frame (cm)".into(),
        sets.iter()
            .map(|s| {
                if s.name == "real" {
                    "0 (itself)".to_string()
                } else {
                    format!("{:.2}", s.eq10_cm)
                }
            })
            .collect(),
        format!(
            "lower; the still mean pose scores {:.2}, the real dance half a song later {:.2}",
            eval.mean_pose_cm, eval.out_of_step_cm
        ),
    ));
    let quality: [Measure; 13] = [
        (
            "joint speed (cm/s)",
            |q| q.joint_speed_cm_s,
            1,
            "closer to real",
        ),
        (
            "kinematic beats per minute",
            |q| q.kinematic_beats_per_min,
            1,
            "closer to real",
        ),
        (
            "BAS, Bailando (mean over music beats)",
            |q| q.bas_bailando,
            4,
            "higher",
        ),
        (
            "BAS, FACT (mean over kinematic beats)",
            |q| q.bas_fact,
            4,
            "higher",
        ),
        (
            "speed at the beats / mean speed",
            |q| q.speed_at_beats,
            3,
            "below 1: slows on the beats",
        ),
        (
            "bar lock R (waltz hip lows, 4/4 foot plants)",
            |q| q.bar_lock,
            3,
            "higher; about 1/√(events) at random",
        ),
        ("PFC × 10⁴", |q| q.pfc, 3, "lower"),
        (
            "planted foot-frames",
            |q| q.planted_share,
            3,
            "closer to real",
        ),
        ("foot-skating ratio", |q| q.skating_ratio, 3, "lower"),
        (
            "foot-skating ratio (Lodge's)",
            |q| q.lodge_skating_ratio,
            3,
            "lower",
        ),
        ("bone length std (cm)", |q| q.bone_std_cm, 2, "lower"),
        (
            "bone length variation (%)",
            |q| q.bone_cv_percent,
            2,
            "lower",
        ),
        ("jerk (m/s³)", |q| q.jerk_m_s3, 1, "closer to real"),
    ];
    for (name, f, digits, better) in quality {
        rows.push((
            name.into(),
            each(&|s| format!("{:.digits$}", f(&s.quality))),
            better.into(),
        ));
    }
    let lock = |f: &dyn Fn(&FootLockQuality) -> String| each(&|s| f(&s.quality.foot_lock));
    rows.push((
        "exported armature: foot-part frames held".into(),
        lock(&|q| format!("{:.3}", q.held_share)),
        "the feet locked over their contacts".into(),
    ));
    rows.push((
        "exported armature: contact drift p99 (cm)".into(),
        lock(&|q| format!("{:.3}", q.drift_p99_cm)),
        "at most 1".into(),
    ));
    rows.push((
        "exported armature: foot skating, unlocked → locked".into(),
        lock(&|q| format!("{:.3} → {:.3}", q.skating_free, q.skating_locked)),
        "lower".into(),
    ));
    rows.push((
        "exported armature: knee speed p99 (deg/s), unlocked → locked".into(),
        lock(&|q| format!("{:.0} → {:.0}", q.knee_p99_free, q.knee_p99_locked)),
        "locked at most 1.1× unlocked: no pops".into(),
    ));
    rows.push((
        "exported armature: heel or toe below the floor p99 (cm), locked".into(),
        lock(&|q| format!("{:.2}", q.below_p99_cm)),
        "at most 1".into(),
    ));
    let waltz: Vec<_> = eval.songs.iter().filter(|s| s.style == "waltz").collect();
    if !waltz.is_empty() {
        let n = waltz.len() as f64;
        let mut values: Vec<String> = (0..eval.methods.len())
            .map(|k| {
                let mean = waltz
                    .iter()
                    .map(|s| s.methods[k].quality.bar_lock)
                    .sum::<f64>()
                    / n;
                format!("{mean:.3}")
            })
            .collect();
        values.push(format!(
            "{:.3}",
            waltz.iter().map(|s| s.real.bar_lock).sum::<f64>() / n
        ));
        rows.push(("bar lock R, waltz songs".into(), values, "higher".into()));
    }
    rows.push((
        "FID_k (to the training dances)".into(),
        each(&|s| opt(s.fid_k, 2)),
        "lower".into(),
    ));
    rows.push((
        "FID_g (to the training dances)".into(),
        each(&|s| opt(s.fid_g, 2)),
        "lower".into(),
    ));
    rows.push((
        "Div_k".into(),
        each(&|s| opt(s.div_k, 2)),
        format!(
            "closer to real; the training dances {:.2}",
            eval.distribution.reference_div[0]
        ),
    ));
    rows.push((
        "Div_g".into(),
        each(&|s| opt(s.div_g, 2)),
        format!(
            "closer to real; the training dances {:.2}",
            eval.distribution.reference_div[1]
        ),
    ));
    rows.push((
        "matching: own dance better aligned".into(),
        each(&|s| format!("{:.0}%", 100.0 * s.matching_share)),
        format!(
            "higher; chance is about 50% ({} pairs)",
            eval.matching_pairs
        ),
    ));
    rows.push((
        "runs of one source dance, median / longest (bars)".into(),
        each(&|s| match &s.composition {
            Some(c) => format!("{:.0} / {}", c.median, c.max),
            None => "n/a".into(),
        }),
        "shorter: composes rather than replays".into(),
    ));
    rows
}

/// The report. `command` is the command line that made it, `about` says
/// what each method is (one line each, in the methods' order), `seeds` the
/// same methods at other seeds beside `eval`'s, when it was run at several.
pub fn render(
    eval: &Evaluation,
    figures: &Figures,
    command: &str,
    about: &[String],
    seeds: Option<&Seeds>,
) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Dance quality on the validation split\n");
    let _ = writeln!(
        md,
        "Model: {}; every dance made with seed {}, next to the real dance on the same songs \
         ({} validation songs, {} frames at 25 fps). Made by\n\n```\n{command}\n```\n\n\
         (from a source checkout, `cargo run --release --` in place of `dance2gltf`); run it \
         again to measure other weights (`--model FILE`).\n",
        eval.model,
        eval.seed,
        eval.songs.len(),
        eval.songs.iter().map(|s| s.frames).sum::<usize>()
    );
    if !about.is_empty() {
        let _ = writeln!(md, "The methods:\n");
        for (m, line) in eval.methods.iter().zip(about) {
            let _ = writeln!(md, "- **{}**: {line}", m.name);
        }
        let _ = writeln!(md);
    }

    let _ = writeln!(md, "## Summary\n");
    let _ = write!(md, "| metric |");
    for m in &eval.methods {
        let _ = write!(md, " {} |", m.name);
    }
    let _ = writeln!(
        md,
        " real | better |\n|---|{}---|---|",
        "---|".repeat(eval.methods.len())
    );
    for (name, values, better) in summary_rows(eval) {
        let _ = writeln!(md, "| {name} | {} | {better} |", values.join(" | "));
    }
    let d = &eval.distribution;
    let _ = writeln!(
        md,
        "\nMeans over the songs (Eq. 10 over all frames). FID and diversity over {} clips of {:.0} s \
         each per set, against {} clips of the training dances.\n",
        d.clips, d.clip_seconds, d.reference_clips
    );

    let _ = writeln!(
        md,
        "Speed around the music beats (smoothed mean joint speed k frames after a beat over the \
         dance's mean speed; mean over the songs; 1 frame = 40 ms):\n"
    );
    let _ = write!(md, "| k |");
    for k in &eval.profile_offsets {
        let _ = write!(md, " {k:+} |");
    }
    let _ = writeln!(md, "\n|---|{}", "---|".repeat(eval.profile_offsets.len()));
    for s in eval.methods.iter().chain([&eval.real]) {
        let _ = write!(md, "| {} |", s.name);
        for v in &s.beat_profile {
            let _ = write!(md, " {v:.3} |");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);

    if let Some(seeds) = seeds {
        let _ = writeln!(
            md,
            "## Across seeds\n\nThe rows a change to the dance is judged on, with each seed's \
             dances (means over the songs; matching in pairs won); the rest of the report is \
             seed {}.\n\n{}",
            eval.seed,
            seeds_table(seeds)
        );
        if let Some(table) = seeds_songs_table(seeds, CHOREO) {
            let _ = writeln!(
                md,
                "The {CHOREO} engine song by song at each seed:\n\n{table}"
            );
        }
    }

    let _ = writeln!(md, "{}", real_or_generated(eval));

    let _ = writeln!(md, "## What the numbers say\n");
    for line in observations(eval) {
        let _ = writeln!(md, "- {line}");
    }

    let _ = writeln!(md, "\n## Per song\n");
    let names: Vec<&str> = eval
        .methods
        .iter()
        .map(|m| m.name.as_str())
        .chain(["real"])
        .collect();
    let _ = writeln!(
        md,
        "Each cell: {}.\n\n| song | style | frames | music beats/min | Eq. 10 cm | speed cm/s | \
         BAS Bailando | BAS FACT | bar lock R | PFC × 10⁴ | skating | skating (Lodge) | \
         skating on the armature, free → locked | runs median / longest | matching |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        names.join(" / ")
    );
    for s in &eval.songs {
        let per = |f: &dyn Fn(&MotionQuality) -> f64, digits: usize| {
            s.methods
                .iter()
                .map(|m| f(&m.quality))
                .chain([f(&s.real)])
                .map(|v| format!("{v:.digits$}"))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let eq10 = s
            .methods
            .iter()
            .map(|m| format!("{:.1}", m.eq10_cm))
            .collect::<Vec<_>>()
            .join(" / ");
        let runs = s
            .methods
            .iter()
            .filter(|m| !m.runs.is_empty())
            .map(|m| {
                let c = super::results::Composition::of(&m.runs);
                format!("{:.0} / {}", c.median, c.max)
            })
            .collect::<Vec<_>>()
            .join(", ");
        let matching = s
            .methods
            .iter()
            .map(|m| m.matching_wins)
            .chain([s.real_matching_wins])
            .map(|w| format!("{w}/{}", s.matching_others))
            .collect::<Vec<_>>()
            .join(" / ");
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {eq10} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {matching} |",
            s.name,
            s.style,
            s.frames,
            s.music_beats_per_min,
            per(&|q| q.joint_speed_cm_s, 1),
            per(&|q| q.bas_bailando, 3),
            per(&|q| q.bas_fact, 3),
            per(&|q| q.bar_lock, 2),
            per(&|q| q.pfc, 2),
            per(&|q| q.skating_ratio, 2),
            per(&|q| q.lodge_skating_ratio, 2),
            armature_skating(s),
            if runs.is_empty() { "n/a".into() } else { runs },
        );
    }
    let _ = writeln!(
        md,
        "\nEq. 10 and the runs are per method (the runs for the choreographies only). Matching: \
         how many of the other songs of the style the song's own dance beats.\n"
    );

    let _ = writeln!(md, "## Figures\n");
    let _ = writeln!(
        md,
        "Bars: blue the real dance, then one colour a method.\n\n![Bailando's BAS per song]({})\n\n\
         ![Joint speed per song]({})\n",
        figures.bas, figures.speed
    );
    let _ = writeln!(
        md,
        "Mean joint speed in the room over the first {:.0} s of each song (Bailando's smoothed \
         envelope, whose minima are the kinematic beats), the real dance on top and one panel a \
         method below, each on its own scale; the grey lines are the music's beats.\n",
        figures.curve_seconds
    );
    for (name, path) in &figures.curves {
        let _ = writeln!(md, "![{name}: joint speed and beats]({path})\n");
    }
    if !figures.sheets.is_empty() {
        let _ = writeln!(
            md,
            "Contact sheets: the exported armature seen from the front of the room, the {CHOREO} \
             engine's dance above the real one, from a third into the song, one figure a second, \
             each centred on its hips; the grey line is the lowest any bone head goes.\n"
        );
    }
    for (name, path) in &figures.sheets {
        let _ = writeln!(md, "![{name}: contact sheet]({path})\n");
    }

    md.push_str(&definitions(eval));
    md
}

/// Plain statements of what the numbers show, each method next to real.
fn observations(eval: &Evaluation) -> Vec<String> {
    let r = &eval.real;
    let mut out = Vec::new();
    for m in &eval.methods {
        let q = &m.quality;
        let ratio = |a: f64, b: f64| a / b.max(1e-9);
        let mut line = format!(
            "**{}**: joints at {:.0}% of the real dances' speed, jerk {:.2}× real, foot skating \
             {:.3} (real {:.3}), BAS {:.4} (real {:.4}), matching {:.0}% (real {:.0}%)",
            m.name,
            100.0 * ratio(q.joint_speed_cm_s, r.quality.joint_speed_cm_s),
            ratio(q.jerk_m_s3, r.quality.jerk_m_s3),
            q.skating_ratio,
            r.quality.skating_ratio,
            q.bas_bailando,
            r.quality.bas_bailando,
            100.0 * m.matching_share,
            100.0 * r.matching_share,
        );
        if let (Some(k), Some(rk), Some(g), Some(rg)) = (m.fid_k, r.fid_k, m.fid_g, r.fid_g) {
            let _ = write!(
                line,
                "; FID_k {:.1}× and FID_g {:.1}× the real dances'",
                ratio(k, rk),
                ratio(g, rg)
            );
        }
        if let Some(c) = &m.composition {
            let _ = write!(
                line,
                "; runs of one source dance: median {:.0}, longest {} bars of {}",
                c.median, c.max, c.bars
            );
        }
        line.push('.');
        out.push(line);
    }
    out.push(format!(
        "Eq. 10: the still mean pose scores {:.2} cm a frame and the real dance compared with \
         itself half a song later {:.2}{}.",
        eval.mean_pose_cm,
        eval.out_of_step_cm,
        if eval.out_of_step_cm > eval.mean_pose_cm {
            ": a dance that moves as the real one does, out of step with it, scores worse than \
             standing still, so Eq. 10 rewards stillness and cannot rank the methods"
        } else {
            ""
        }
    ));
    out.push(
        "Feet: ballroom dancers glide their feet over the floor, so the real dances skate by \
         this definition too. Bones: the retargeted armature has fixed bones, so in the \
         exported files their variation is zero."
            .into(),
    );
    out
}

/// The metric definitions, with the constants in force.
fn definitions(eval: &Evaluation) -> String {
    let d = &eval.distribution;
    format!(
        "## Definitions\n\n\
         All measures use the world joint positions of the 21 joints (cm, +Y up, 25 fps): a \
         method's dance is its 67 values per frame placed in the room by integrating its \
         root-motion channels from the real dance's first position; the real dance is the \
         capture with spurs removed. The field's numbers (AIST++, 60 fps, SMPL joints) are not \
         comparable with these.\n\n\
         - **Eq. 10** (the paper): the mean over frames of the Euclidean distance between the \
         63 facing-normalised pose features of a dance and the real dance (cm). The mean \
         pose is the training split's mean held still.\n\
         - **BAS, Bailando**: kinematic beats are the strict local minima of the mean joint \
         speed smoothed by a Gaussian of σ = {SMOOTH_FRAMES} frames (Bailando's 5 frames at \
         60 fps); the score is the mean over the music beats (the analysis' beat tracker) of \
         exp(−d²/2σ²), d the distance to the nearest kinematic beat, σ = {:.0} ms.\n\
         - **BAS, FACT**: kinematic beats are the minima over ±{FACT_ORDER} frames (FACT's 10 at \
         60 fps) of the summed joint speed, not smoothed; the mean runs over the kinematic \
         beats, d being the distance to the nearest music beat. Not comparable with Bailando's.\n\
         - **Speed at the beats**: the same smoothed speed at the music beats over its mean \
         over the song: below 1 when the dance slows on the beats.\n\
         - **Bar lock**: for the waltz, the hips' low points (strict local minima of the \
         pelvis height smoothed by a Gaussian of 2 frames that lie in the lowest {:.0}% of the \
         heights within {LOW_WINDOW_SECONDS:.0} s around them); for the 4/4 styles, the foot \
         plants (a foot becoming planted, below). Each is located in the song's beat grid (the \
         beat tracker's beats) folded by 3 beats (waltz) or 4, its phase 0 to 1 over the fold; \
         R = |mean exp(2πi phase)|: 1 when every event falls at the same point of the bar, \
         about 1/√n for n events at random.\n\
         - **FID_k, FID_g**: Fréchet distance between Gaussians fitted to clip features, both \
         sets standardised with the reference set's mean and deviation (as Bailando does). Clips \
         are consecutive {CLIP_FRAMES} frames ({:.0} s; a shorter rest is dropped). The \
         reference is the real dances of the training split; the sets compared with it are \
         the dances to the validation songs. Kinetic features (63): per joint, the mean \
         horizontal and vertical kinetic energy per unit mass and the mean acceleration, with \
         velocities and accelerations as central differences over ±{KINETIC_WINDOW} frames in \
         m and s (the AIST++ feature without its division slip). Geometric features (32): the \
         AIST++ relational features (Müller et al.) on our joints: root = pelvis (midpoint of \
         the waist sides), hips = waist sides, chest = the waist (sternum) joint, belly = \
         midpoint of pelvis and chest, neck = midpoint of the shoulders, toes = toe joints; \
         thresholds are the AIST++ multiples of the humerus ({:.1} cm), shoulder width ({:.1} \
         cm) and hip width ({:.1} cm), medians over the reference set; velocity thresholds are \
         those multiples per second with true 25 fps velocities; the floor is the motion's \
         floor (below). A clip's feature is the share of its frames where each relation \
         holds.\n\
         - **Div_k, Div_g**: the mean Euclidean distance between all pairs of a set's \
         standardised clip features.\n\
         - **PFC** (EDGE): per frame, the product of both feet's horizontal speeds (each foot \
         the slower of ankle and toe, m per frame) and the pelvis acceleration (vertical part \
         clamped at 0) over the clip's largest; the mean over frames, per song, × {PFC_SCALE:.0}; \
         averaged over songs. One song is one clip.\n\
         - **Foot skating**: a foot is planted in a frame when its lower point (heel or toe) is \
         within {PLANTED_CM} cm of the floor, the {:.0}% quantile of the lowest heel or toe over \
         the song's frames; a planted foot skates when that point moves horizontally faster \
         than {SKATE_CM_S} cm/s (1 cm a frame). The ratio is skating over planted foot-frames.\n\
         - **Foot skating (Lodge's)**, as Lodge's `metric/foot_skating.py` defines it: the floor \
         is the toes' height in the first frame; a foot is in contact while its ankle is within \
         {LODGE_ANKLE_CM} cm and its toe within {LODGE_TOE_CM} cm of it, and slides when its \
         ankle or toe moves more than {LODGE_SLIDE_CM} cm to the next frame (the absolute mean \
         of the x and z moves); per foot, sliding over contact frames, then the mean of the \
         feet. A floor read off one frame is only as good as that frame: where the first frame \
         does not stand on the floor, the whole dance's ratio is off.\n\
         - **Exported armature** (the foot lock): each dance retargeted as `dance2gltf SONG` \
         retargets it (an armature fitted to it, 1.62 m tall, solved at 25 fps) and measured on \
         the bones' heads, with its feet locked over the contacts found in it and without. Held: \
         the share of foot-part frames (heel and toe of both feet) in a contact. Contact drift: \
         per contact frame, the held bone head's (the ankle for the heel, the ball of the foot \
         for the toe) distance from its mean place over the contact. Skating as above, with the \
         lower of each foot's ankle and ball bone heads as its point. Knee speed: the shin's \
         turn relative to the thigh per second. Below the floor: how deep the lower of each \
         foot's heel and toe goes below the floor the contacts are found on (the {:.0}% quantile \
         over the {FLOOR_WINDOW_S} s around each frame). Drift, knee speed and depth are 99th \
         percentiles over the song's frames; each figure is then the mean over the songs. The \
         real dance is the capture as above, without its hand-direction points, so its figures \
         differ a little from `export-dataset`'s.\n\
         - **Bone length**: for each of the stick figure's 21 bones, the standard deviation of \
         its length over the song, and that over its mean length; averaged over bones.\n\
         - **Jerk**: the magnitude of the third finite difference of each joint's position \
         (m/s³), averaged over joints and frames.\n\
         - **Joint speed**: mean speed of the joints relative to the pelvis in the \
         facing-normalised frame (as in the training report).\n\
         - **Matching** (the paper's experiment, automatic): for each validation song and each \
         other dataset song of its style, the validation song's own dance against the dance \
         the same method made for the other song, over their common length, by Bailando's BAS \
         on the validation song's beats; the share of pairs the own dance scores higher (ties \
         lose). The same is done with the real dances.\n\
         - **Runs**: for a choreography, the lengths of the runs of consecutive bars that \
         follow one another in the same source dance, over all validation songs.\n",
        1000.0 * SIGMA_SECONDS,
        100.0 * LOW_SHARE,
        d.clip_seconds,
        d.scale_cm[0],
        d.scale_cm[1],
        d.scale_cm[2],
        100.0 * FLOOR_QUANTILE,
        100.0 * FLOOR_QUANTILE,
    )
}

/// A song's skating on the exported armature, its feet free and locked, per
/// method and for the real dance (`0.39→0.36 / ...`).
fn armature_skating(s: &super::results::SongQuality) -> String {
    s.methods
        .iter()
        .map(|m| &m.quality)
        .chain([&s.real])
        .map(|q| {
            format!(
                "{:.2}→{:.2}",
                q.foot_lock.skating_free, q.foot_lock.skating_locked
            )
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The across-seeds row of the real-or-generated test.
const REAL_OR_GENERATED: &str = "real or generated, balanced accuracy";

/// The real-or-generated section: each method's balanced accuracy (both
/// classifiers, the worst song, the white-noise control), the default
/// engine song by song, its heaviest features and its named tells.
fn real_or_generated(eval: &Evaluation) -> String {
    use super::real_or_generated::{C, CLIP_FRAMES, HOP_FRAMES, TREES};
    let mut md = String::new();
    let fps = crate::features::FPS;
    let _ = writeln!(
        md,
        "## Real or generated\n\n\
         Can a classifier tell a method's dances from the real ones? Clips of {:.0} s ({:.0} s \
         apart) of the exported armature's bone heads (each bone's speed, acceleration and \
         jerk, its place against the hips, each foot part's planted share and sliding, the \
         travel), each song's clips scored by classifiers trained on the other songs' (leave \
         one song out): logistic regression (standardised, C = {C}) and a random forest \
         ({TREES} trees, seeded). Both also learn the training songs' real clips with white \
         noise as generated. Balanced accuracy: 0.5 where it cannot tell, 1.0 where it \
         always can; the report's figure is the better classifier's. The real row is the \
         control: each song's real clips dealt at random into two labelled halves. White \
         noise: how often the held-out song's real clips are called generated, clean and \
         with {:.0} mm of white noise on every bone head (a dance must not pass by \
         shaking).\n",
        CLIP_FRAMES as f64 / fps,
        HOP_FRAMES as f64 / fps,
        super::evaluate::NOISE_M * 1000.0
    );
    let _ = writeln!(
        md,
        "| method | linear | forest | worst song | real called generated, clean → noisy \
         (linear; forest) | clips (real, generated) |\n|---|---:|---:|---|---|---|"
    );
    for s in eval.methods.iter().chain([&eval.real]) {
        let Some(d) = &s.detection else { continue };
        let worst = d
            .per_song()
            .iter()
            .zip(&d.songs)
            .max_by(|a, b| a.0.total_cmp(b.0))
            .map(|(v, n)| format!("{v:.2} ({})", n.replace("DANCE_", "")))
            .unwrap_or_default();
        let noise = d.noise.map_or("n/a".to_string(), |(l, f)| {
            format!(
                "{:.0}% → {:.0}%; {:.0}% → {:.0}%",
                l.clean * 100.0,
                l.noisy * 100.0,
                f.clean * 100.0,
                f.noisy * 100.0
            )
        });
        let name = if s.name == "real" {
            "real (random halves)"
        } else {
            s.name.as_str()
        };
        let _ = writeln!(
            md,
            "| {name} | {:.3} | {:.3} | {worst} | {noise} | {}, {} |",
            d.linear.pooled, d.forest.pooled, d.clips.0, d.clips.1
        );
    }
    let Some(d) = eval
        .methods
        .iter()
        .find(|m| m.name == CHOREO)
        .and_then(|m| m.detection.as_ref())
    else {
        return md;
    };
    let _ = writeln!(
        md,
        "\nThe {CHOREO} engine song by song (linear / forest):\n\n| song | linear | forest |\n\
         |---|---:|---:|"
    );
    for (k, name) in d.songs.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} |",
            name.replace("DANCE_", ""),
            d.linear.songs[k],
            d.forest.songs[k]
        );
    }
    let _ = writeln!(
        md,
        "\nWhat gives the {CHOREO} engine's dances away: the features that weigh most in the \
         linear classifier trained on every song (weight on the standardised feature; above 0 \
         it speaks for real):\n\n| feature | weight | real | generated |\n|---|---:|---:|---:|"
    );
    for w in &d.weights {
        let _ = writeln!(
            md,
            "| {} | {:+.3} | {:.4} | {:.4} |",
            w.name, w.weight, w.real, w.generated
        );
    }
    let _ = writeln!(
        md,
        "\nThe named tells, over every clip:\n\n| tell | real | {CHOREO} | off real | asked |\n\
         |---|---:|---:|---:|---|"
    );
    for t in &d.tells {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {:.4} | {:+.1}% | within {:.0}% |",
            t.name,
            t.real,
            t.generated,
            t.off() * 100.0,
            t.within * 100.0
        );
    }
    md
}

/// The mean of the finite values, `None` if any is missing.
fn seeds_mean(values: &[Option<f64>]) -> Option<f64> {
    let all: Option<Vec<f64>> = values.iter().map(|v| v.filter(|x| x.is_finite())).collect();
    all.filter(|a| !a.is_empty())
        .map(|a| a.iter().sum::<f64>() / a.len() as f64)
}

/// A table's head: `first` (what a row is), the metric, a column per seed,
/// the seeds together and what is better.
fn seeds_head(first: &str, seeds: &[u64]) -> String {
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
fn seeds_row(
    md: &mut String,
    who: &str,
    metric: &str,
    values: &[Option<f64>],
    digits: usize,
    better: &str,
) {
    let cells: Vec<String> = values.iter().map(|&v| opt(v, digits)).collect();
    let _ = writeln!(
        md,
        "| {who} | {metric} | {} | {} (mean) | {better} |",
        cells.join(" | "),
        opt(seeds_mean(values), digits)
    );
}

/// Writes `at`'s rows for `who`: BAS, bar lock and skating, then `extra`'s
/// rows, then the pairs won, of `pairs` at each seed.
fn seeds_rows(
    md: &mut String,
    who: &str,
    at: &AtSeeds,
    extra: &[(&str, &[Option<f64>])],
    pairs: usize,
) {
    let some = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
    seeds_row(
        md,
        who,
        "BAS (Bailando)",
        &some(&at.bas_bailando),
        4,
        "higher",
    );
    seeds_row(md, who, "bar lock R", &some(&at.bar_lock), 3, "higher");
    seeds_row(
        md,
        who,
        "foot-skating ratio",
        &some(&at.skating_ratio),
        3,
        "lower",
    );
    for (metric, values) in extra {
        seeds_row(md, who, metric, values, 2, "lower");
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
fn seeds_table(seeds: &Seeds) -> String {
    let mut md = seeds_head("method", &seeds.seeds);
    for m in &seeds.methods {
        let fid = [
            ("FID_k", m.fid_k.as_slice()),
            ("FID_g", m.fid_g.as_slice()),
            (REAL_OR_GENERATED, m.real_or_generated.as_slice()),
        ];
        seeds_rows(&mut md, &m.name, &m.at, &fid, seeds.matching_pairs);
    }
    md
}

/// The method called `method` song by song: a row per song and measure, a
/// column per seed, then the mean over the seeds (for matching, the song's
/// pairs won of all the seeds'); `None` without that method.
fn seeds_songs_table(seeds: &Seeds, method: &str) -> Option<String> {
    let m = seeds.methods.iter().find(|m| m.name == method)?;
    let mut md = seeds_head("song", &seeds.seeds);
    for song in &m.songs {
        let name = song.name.replace("DANCE_", "");
        let extra = [(REAL_OR_GENERATED, song.real_or_generated.as_slice())];
        seeds_rows(&mut md, &name, &song.at, &extra, song.matching_pairs);
    }
    Some(md)
}
