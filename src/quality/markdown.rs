//! The evaluation as a Markdown report: a summary table (generated next to
//! real), a table per song, the figures, what the numbers say, and the
//! definitions with the thresholds in force.

use std::fmt::Write;

use super::beats::{FACT_ORDER, SIGMA_SECONDS, SMOOTH_FRAMES};
use super::evaluate::{CLIP_FRAMES, Evaluation, MotionQuality, PFC_SCALE};
use super::feet::{FLOOR_QUANTILE, PLANTED_CM, SKATE_CM_S};
use super::fid::KINETIC_WINDOW;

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
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "n/a".to_string(),
    }
}

/// The report. `command` is the command line that made it.
pub fn render(eval: &Evaluation, figures: &Figures, command: &str) -> String {
    let mut md = String::new();
    let (g, r) = (&eval.generated, &eval.real);
    let d = &eval.distribution;
    let m = &eval.matching;
    let _ = writeln!(md, "# Dance quality on the validation split\n");
    let _ = writeln!(
        md,
        "Model: {}; every dance generated with seed {}, next to the real dance on the \
         same songs ({} validation songs, {} frames at 25 fps). Made by\n\n```\n{command}\n```\n\n\
         (from a source checkout, `cargo run --release --` in place of `dance2gltf`); run it \
         again to measure other weights (`--model FILE`).\n",
        eval.model,
        eval.seed,
        eval.songs.len(),
        eval.songs.iter().map(|s| s.frames).sum::<usize>()
    );

    let _ = writeln!(md, "## Summary\n");
    let _ = writeln!(
        md,
        "| metric | generated | real | better |\n|---|---|---|---|"
    );
    let row = |md: &mut String, name: &str, g: String, r: String, better: &str| {
        let _ = writeln!(md, "| {name} | {g} | {r} | {better} |");
    };
    row(
        &mut md,
        "Eq. 10 per frame (cm)",
        format!("{:.2}", eval.eq10_cm),
        "0 (itself)".into(),
        &format!(
            "lower; the still mean pose scores {:.2}, the real dance half a song later {:.2}",
            eval.mean_pose_cm, eval.out_of_step_cm
        ),
    );
    let q = |f: fn(&MotionQuality) -> f64, digits: usize| {
        (format!("{:.digits$}", f(g)), format!("{:.digits$}", f(r)))
    };
    for (name, f, digits, better) in [
        (
            "joint speed (cm/s)",
            (|q: &MotionQuality| q.joint_speed_cm_s) as fn(&MotionQuality) -> f64,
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
        ("PFC × 10⁴", |q| q.pfc, 3, "lower"),
        (
            "planted foot-frames",
            |q| q.planted_share,
            3,
            "closer to real",
        ),
        ("foot-skating ratio", |q| q.skating_ratio, 3, "lower"),
        ("bone length std (cm)", |q| q.bone_std_cm, 2, "lower"),
        (
            "bone length variation (%)",
            |q| q.bone_cv_percent,
            2,
            "lower",
        ),
        ("jerk (m/s³)", |q| q.jerk_m_s3, 1, "closer to real"),
    ] {
        let (gv, rv) = q(f, digits);
        row(&mut md, name, gv, rv, better);
    }
    row(
        &mut md,
        "FID_k (to the training dances)",
        opt(d.fid_k.generated, 2),
        opt(d.fid_k.real, 2),
        "lower",
    );
    row(
        &mut md,
        "FID_g (to the training dances)",
        opt(d.fid_g.generated, 2),
        opt(d.fid_g.real, 2),
        "lower",
    );
    row(
        &mut md,
        "Div_k",
        opt(d.div_k.generated, 2),
        opt(d.div_k.real, 2),
        &format!(
            "closer to real; the training dances {:.2}",
            d.reference_div[0]
        ),
    );
    row(
        &mut md,
        "Div_g",
        opt(d.div_g.generated, 2),
        opt(d.div_g.real, 2),
        &format!(
            "closer to real; the training dances {:.2}",
            d.reference_div[1]
        ),
    );
    row(
        &mut md,
        "matching: own dance better aligned",
        format!("{:.0}%", 100.0 * m.generated_share),
        format!("{:.0}%", 100.0 * m.real_share),
        &format!("higher; chance is about 50% ({} pairs)", m.pairs),
    );
    let _ = writeln!(
        md,
        "\nMeans over the songs (Eq. 10 over all frames). FID and diversity over {} clips of {:.0} s \
         each (generated, and as many real), against {} clips of the training dances.\n",
        d.clips, d.clip_seconds, d.reference_clips
    );

    let bp = &eval.beat_profile;
    let _ = writeln!(
        md,
        "Speed around the music beats (smoothed mean joint speed k frames after a beat over the \
         dance's mean speed; mean over the songs; 1 frame = 40 ms):\n"
    );
    let _ = write!(md, "| k |");
    for k in &bp.offsets {
        let _ = write!(md, " {k:+} |");
    }
    let _ = writeln!(md, "\n|---|{}", "---|".repeat(bp.offsets.len()));
    for (who, values) in [("generated", &bp.generated), ("real", &bp.real)] {
        let _ = write!(md, "| {who} |");
        for v in values {
            let _ = write!(md, " {v:.3} |");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);

    let _ = writeln!(md, "## What the numbers say\n");
    for line in observations(eval) {
        let _ = writeln!(md, "- {line}");
    }

    let _ = writeln!(md, "\n## Per song\n");
    let _ = writeln!(
        md,
        "| song | style | frames | music beats/min | Eq. 10 cm | mean pose cm | speed cm/s gen / real | \
         BAS Bailando gen / real | BAS FACT gen / real | PFC gen / real | skating gen / real | \
         matching gen / real |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (s, mrow) in eval.songs.iter().zip(&m.songs) {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.2} | {:.2} | {:.1} / {:.1} | {:.4} / {:.4} | {:.4} / {:.4} | \
             {:.3} / {:.3} | {:.3} / {:.3} | {}/{} / {}/{} |",
            s.name,
            s.style,
            s.frames,
            s.music_beats_per_min,
            s.eq10_cm,
            s.mean_pose_cm,
            s.generated.joint_speed_cm_s,
            s.real.joint_speed_cm_s,
            s.generated.bas_bailando,
            s.real.bas_bailando,
            s.generated.bas_fact,
            s.real.bas_fact,
            s.generated.pfc,
            s.real.pfc,
            s.generated.skating_ratio,
            s.real.skating_ratio,
            mrow.generated_wins,
            mrow.others,
            mrow.real_wins,
            mrow.others,
        );
    }
    let _ = writeln!(
        md,
        "\nMatching: how many of the other songs of the style the song's own dance beats.\n"
    );

    let _ = writeln!(md, "## Figures\n");
    let _ = writeln!(
        md,
        "Bars: blue the real dance, orange the generated one.\n\n![Bailando's BAS per song]({})\n\n\
         ![Joint speed per song]({})\n",
        figures.bas, figures.speed
    );
    let _ = writeln!(
        md,
        "Mean joint speed in the room over the first {:.0} s of each song (Bailando's smoothed envelope, whose \
         minima are the kinematic beats), real above, generated below, each on its own scale; the \
         grey lines are the music's beats.\n",
        figures.curve_seconds
    );
    for (name, path) in &figures.curves {
        let _ = writeln!(md, "![{name}: joint speed and beats]({path})\n");
    }

    md.push_str(&definitions(eval));
    md
}

/// Plain statements of what the numbers show, generated next to real.
fn observations(eval: &Evaluation) -> Vec<String> {
    let (g, r) = (&eval.generated, &eval.real);
    let d = &eval.distribution;
    let mut out = Vec::new();
    let ratio = g.joint_speed_cm_s / r.joint_speed_cm_s.max(1e-9);
    out.push(format!(
        "The generated dances move their joints at {:.0}% of the real dances' speed{}.",
        100.0 * ratio,
        if ratio < 0.3 {
            ": they barely move, so every motion measure below describes a near-still figure"
        } else {
            ""
        }
    ));
    out.push(format!(
        "Eq. 10: {:.2} cm a frame against {:.2} for the still mean pose ({}), and {:.2} for \
         the real dance compared with itself half a song later{}.",
        eval.eq10_cm,
        eval.mean_pose_cm,
        if eval.eq10_cm < eval.mean_pose_cm {
            "better than standing still in the average pose"
        } else {
            "no better than standing still in the average pose"
        },
        eval.out_of_step_cm,
        if eval.out_of_step_cm > eval.mean_pose_cm {
            ": a dance that moves as the real one does, out of step with it, scores worse than \
             standing still, so Eq. 10 alone rewards a model that stops moving"
        } else {
            ""
        }
    ));
    out.push(format!(
        "Beat alignment (Bailando): {:.4} generated, {:.4} real (FACT's: {:.4} and {:.4}).{}",
        g.bas_bailando,
        r.bas_bailando,
        g.bas_fact,
        r.bas_fact,
        if ratio < 0.3 {
            " For a near-still figure the kinematic beats are the minima of a tiny speed \
             envelope, so the score alone says little; the matching experiment and the speed \
             around the beats show whether the motion follows the music."
        } else {
            ""
        }
    ));
    if let (Some(gk), Some(rk), Some(gg), Some(rg)) = (
        d.fid_k.generated,
        d.fid_k.real,
        d.fid_g.generated,
        d.fid_g.real,
    ) {
        out.push(format!(
            "FID_k {gk:.2} generated against {rk:.2} real, FID_g {gg:.2} against {rg:.2}: the \
             generated motion's distribution is {:.0}× (kinetic) and {:.0}× (geometric) as far \
             from the training dances as the real validation dances are.",
            gk / rk.max(1e-9),
            gg / rg.max(1e-9)
        ));
    }
    let m = &eval.matching;
    let mut matching = format!(
        "Matching: the own dance is better aligned with its song in {:.0}% of {} pairs \
         (real dances: {:.0}%; chance is about 50%).",
        100.0 * m.generated_share,
        m.pairs,
        100.0 * m.real_share
    );
    if m.generated_share < 0.4 {
        let _ = write!(
            matching,
            " Below chance. Over the pairs' lengths the own generated dances have {:.1} \
             kinematic beats a minute, the other songs' {:.1}, so the count of minima does not \
             explain it.",
            m.generated_own_beats_per_min, m.generated_other_beats_per_min,
        );
        let bp = &eval.beat_profile;
        let extreme = |better: fn(f64, f64) -> bool| {
            let mut at = 0;
            for (i, &v) in bp.generated.iter().enumerate() {
                if better(v, bp.generated[at]) {
                    at = i;
                }
            }
            (bp.offsets[at], bp.generated[at])
        };
        let (kmax, vmax) = extreme(|a, b| a > b);
        let (kmin, vmin) = extreme(|a, b| a < b);
        let _ = write!(
            matching,
            " Around their own song's beats the generated dances are fastest {kmax:+} frames \
             from the beat ({vmax:.3} of their mean speed) and slowest at {kmin:+} \
             ({vmin:.3}){}",
            if kmax.abs() <= 2 {
                ": a speed peak at the beat keeps the minima, BAS's kinematic beats, off it, \
                 while a dance made for other music lands on these beats by chance."
            } else {
                "."
            }
        );
    }
    out.push(matching);
    out.push(format!(
        "Feet: skating ratio {:.3} generated, {:.3} real; PFC {:.3} against {:.3}. Ballroom \
         dancers glide their feet over the floor, so the real dances skate by this definition \
         too.{}",
        g.skating_ratio,
        r.skating_ratio,
        g.pfc,
        r.pfc,
        if ratio < 0.3 {
            " Feet that hardly move score near 0 on both, so here the low generated values \
             say nothing good about the feet."
        } else {
            ""
        }
    ));
    out.push(format!(
        "Bones: the generated joints stretch their bones by {:.2} cm ({:.2}%) on average, the \
         captured ones by {:.2} cm ({:.2}%, marker noise); the retargeted armature has fixed \
         bones, so in the exported files this variation is zero.",
        g.bone_std_cm, g.bone_cv_percent, r.bone_std_cm, r.bone_cv_percent
    ));
    out
}

/// The metric definitions, with the constants in force.
fn definitions(eval: &Evaluation) -> String {
    let d = &eval.distribution;
    format!(
        "## Definitions\n\n\
         All measures use the world joint positions of the 21 joints (cm, +Y up, 25 fps): the \
         generated dance is the model's 67 values per frame placed in the room by integrating \
         its root-motion channels from the real dance's first position; the real dance is the \
         capture with spurs removed. The field's numbers (AIST++, 60 fps, SMPL joints) are not \
         comparable with these.\n\n\
         - **Eq. 10** (the paper): the mean over frames of the Euclidean distance between the \
         63 facing-normalised pose features of the generated and the real dance (cm). The mean \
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
         - **FID_k, FID_g**: Fréchet distance between Gaussians fitted to clip features, both \
         sets standardised with the reference set's mean and deviation (as Bailando does). Clips \
         are consecutive {CLIP_FRAMES} frames ({:.0} s; a shorter rest is dropped). The \
         reference is the real dances of the training split; \"generated\" and \"real\" are the \
         dances to the validation songs. Kinetic features (63): per joint, the mean horizontal \
         and vertical kinetic energy per unit mass and the mean acceleration, with velocities \
         and accelerations as central differences over ±{KINETIC_WINDOW} frames in m and s (the \
         AIST++ feature without its division slip). Geometric features (32): the AIST++ \
         relational features (Müller et al.) on our joints: root = pelvis (midpoint of the \
         waist sides), hips = waist sides, chest = the waist (sternum) joint, belly = midpoint \
         of pelvis and chest, neck = midpoint of the shoulders, toes = toe joints; thresholds \
         are the AIST++ multiples of the humerus ({:.1} cm), shoulder width ({:.1} cm) and hip \
         width ({:.1} cm), medians over the reference set; velocity thresholds are those \
         multiples per second with true 25 fps velocities; the floor is the motion's floor \
         (below). A clip's feature is the share of its frames where each relation holds.\n\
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
         - **Bone length**: for each of the stick figure's 21 bones, the standard deviation of \
         its length over the song, and that over its mean length; averaged over bones.\n\
         - **Jerk**: the magnitude of the third finite difference of each joint's position \
         (m/s³), averaged over joints and frames.\n\
         - **Joint speed**: mean speed of the joints relative to the pelvis in the \
         facing-normalised frame (as in the training report).\n\
         - **Matching** (the paper's experiment, automatic): for each validation song and each \
         other dataset song of its style, the validation song's own dance against the dance \
         made for the other song, over their common length, by Bailando's BAS on the \
         validation song's beats; the share of pairs the own dance scores higher (ties lose). \
         The same is done with the real dances.\n",
        1000.0 * SIGMA_SECONDS,
        d.clip_seconds,
        d.scale_cm[0],
        d.scale_cm[1],
        d.scale_cm[2],
        100.0 * FLOOR_QUANTILE,
    )
}
