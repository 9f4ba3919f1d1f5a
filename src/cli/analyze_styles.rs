//! `dance2gltf analyze-styles [--data DIR] [--write FILE] [--json]`: how well
//! the style classifier tells the dataset's styles apart, each song
//! classified by a classifier trained on all the other songs, next to the
//! tempo and metre rules, each song's metre as heard ([`crate::hearing::metre`])
//! and its tempo by the tracker and as a dancer counts it
//! ([`crate::hearing::count`]), checked against the dancers' own bar in the
//! captured motion ([`crate::measure::period`]), and how far the stated
//! probabilities can be trusted ([`Calibration`]); `--write`
//! saves the songs' rhythm signatures as the table the classifier ships
//! with.

use std::path::PathBuf;

use anyhow::Context;
use serde::Serialize;

use crate::features::{Analysis, analyze_file};
use crate::hearing::check::Confusion;
use crate::hearing::count::{Count, count, tracked};
use crate::hearing::metre::{Metre, metre};
use crate::hearing::songs::{self, LeftOut};
use crate::hearing::{Guess, metre_weighted, rhythm, rules};
use crate::measure::period::{bar_period, beats_a_repeat};
use crate::measure::timing::{Circular, KEEPS_TO_THE_BAR, bar_lock_in};
use crate::motion::{self, Style, target::captured_joints};

/// Arguments of `dance2gltf analyze-styles`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Write the songs' styles and rhythm signatures to this CSV file (the
    /// classifier's table, `assets/styles/songs.csv`).
    #[arg(long, value_name = "FILE")]
    pub write: Option<PathBuf>,
    /// Print the result as JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// One song's line of the result.
#[derive(Debug, Serialize)]
struct Line {
    song: String,
    style: Style,
    /// Beats a bar heard in its music (none when too short to hear).
    metre: Option<usize>,
    /// How sure that metre is, 0 to 1.
    metre_confidence: Option<f64>,
    /// The classifier's pick, trained without this song, within the metre
    /// heard ([`metre_weighted`]).
    learned: Option<Style>,
    /// Its probability.
    probability: Option<f64>,
    /// The classifier's picks for the song played slower and faster
    /// ([`songs::PLAYED_AT`] other than 1).
    learned_played_at: Vec<PlayedAt>,
    /// The rules' pick.
    rules: Style,
    /// The beat tracker's tempo, BPM.
    tempo: f64,
    /// The tempo a dancer counts ([`crate::hearing::count`]).
    dance_tempo: f64,
    /// Beats a bar of its dance.
    beats_per_bar: usize,
    /// The dancers' bar in the captured motion, s ([`bar_period`]).
    dancers_bar: Option<f64>,
    /// How many beats of the dance tempo the dancers' bar spans.
    dance_beats_a_bar: Option<usize>,
    /// How many beats of the tracker's tempo (halved above 160 BPM, as the
    /// count does without a metre) the dancers' bar spans.
    tracker_beats_a_bar: Option<usize>,
    /// Where in the bars found in the music the dancers' bar events fall
    /// (a waltz's hips low, the others' foot plants; docs/choreography.md).
    bar_lock: Circular,
    /// The same with the capture's frames spread over the span of the song
    /// its config gives ([`crate::motion::span`]), not one frame a frame
    /// from its start.
    bar_lock_over_span: Circular,
}

impl Line {
    /// Whether the dancers' bar is the style's bar at the dance tempo.
    fn dance_tempo_agrees(&self) -> bool {
        self.dance_beats_a_bar == Some(self.beats_per_bar)
    }

    /// Whether it is at the tracker's tempo.
    fn tracker_tempo_agrees(&self) -> bool {
        self.tracker_beats_a_bar == Some(self.beats_per_bar)
    }
}

/// The classifier's pick for a song played at another tempo.
#[derive(Debug, Serialize)]
struct PlayedAt {
    /// The tempo, a multiple of the recording's.
    played_at: f64,
    /// The pick, trained without the song.
    learned: Option<Style>,
}

/// How many songs the classifier gets right at one tempo.
#[derive(Debug, Serialize)]
struct RightAt {
    played_at: f64,
    right: usize,
}

/// A song's tempos, and the dancers' bar in its capture.
struct Tempos {
    /// The beat tracker's, BPM.
    tracker: f64,
    /// The tracker's as counted without a metre (halved above 160 BPM).
    tracked: f64,
    /// The counted one, BPM.
    dance: f64,
    /// The metre heard.
    metre: Option<Metre>,
    /// Beats a bar of the dance.
    beats_per_bar: usize,
    /// The dancers' bar, s.
    dancers_bar: Option<f64>,
    /// The dancers' events in the bars of the count.
    bar_lock: Circular,
    /// The same, the capture spread over its span.
    bar_lock_over_span: Circular,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Report {
    songs: Vec<Line>,
    learned_right: usize,
    /// The same, the songs played slower and faster.
    learned_right_played_at: Vec<RightAt>,
    rules_right: usize,
    /// Songs whose metre heard is their style's.
    metre_right: usize,
    /// How far the learned picks' probabilities can be trusted.
    calibration: Calibration,
    /// Songs whose dancers' bar is their style's bar at the dance tempo.
    dance_tempo_agrees: usize,
    /// The same at the tracker's tempo.
    tracker_tempo_agrees: usize,
    /// Waltzes whose hips keep to the bars found in their music
    /// ([`KEEPS_TO_THE_BAR`]).
    waltzes_keep_to_their_bars: usize,
    /// The agreement of those waltzes' mean phases from song to song.
    waltzes_mean_phases: Circular,
    /// The same two with each capture spread over its span.
    waltzes_keep_to_their_bars_over_span: usize,
    waltzes_mean_phases_over_span: Circular,
}

/// How far the learned picks' probabilities (each song left out) mean what
/// they say.
#[derive(Debug, Serialize)]
struct Calibration {
    /// Songs picked at [`SURE_PICK`] or more.
    called_sure: usize,
    /// Of those, the right ones.
    called_sure_right: usize,
    /// The probabilities of the wrong picks, largest first.
    wrong_at: Vec<f64>,
}

/// A pick at this probability or more is called sure.
const SURE_PICK: f64 = 0.8;

impl Calibration {
    fn of(lines: &[Line]) -> Calibration {
        let sure: Vec<&Line> = lines
            .iter()
            .filter(|l| l.probability.is_some_and(|p| p >= SURE_PICK))
            .collect();
        let mut wrong_at: Vec<f64> = lines
            .iter()
            .filter(|l| l.learned != Some(l.style))
            .filter_map(|l| l.probability)
            .collect();
        wrong_at.sort_by(|a, b| b.total_cmp(a));
        Calibration {
            called_sure: sure.len(),
            called_sure_right: sure.iter().filter(|l| l.learned == Some(l.style)).count(),
            wrong_at,
        }
    }
}

/// The mean phases of the waltzes whose bar lock (as `lock` reads it from
/// a line) keeps to the bar, and how well they agree.
fn waltz_phases(lines: &[Line], lock: impl Fn(&Line) -> Circular) -> (usize, Circular) {
    let locked: Vec<f64> = lines
        .iter()
        .filter(|l| l.style == Style::WALTZ)
        .map(lock)
        .filter(|c| c.r >= KEEPS_TO_THE_BAR)
        .map(|c| c.mean)
        .collect();
    (locked.len(), Circular::of(locked))
}

/// The tempos and bars of one dataset sequence whose song is `analysis`
/// (see [`Tempos`]).
fn tempos_of(seq: &motion::Sequence, analysis: &Analysis, count: &Count) -> Tempos {
    let poses = captured_joints(seq);
    // The song's beats in frames of the dance, which starts at
    // `start_position` of the song, one frame a frame or spread over its
    // span.
    let bars = count.bars(analysis, seq.beats_per_bar);
    let span = seq.span();
    let from_start: Vec<f64> = bars
        .beats
        .iter()
        .map(|b| b - seq.start_position as f64)
        .collect();
    let over_span: Vec<f64> = bars.beats.iter().map(|&b| span.capture_frame(b)).collect();
    Tempos {
        tracker: analysis.tempo,
        tracked: tracked(analysis).tempo,
        dance: count.tempo,
        metre: count.metre,
        beats_per_bar: seq.beats_per_bar,
        dancers_bar: bar_period(&poses, seq.style),
        bar_lock: bar_lock_in(&poses, &from_start, seq.beats_per_bar, seq.style),
        bar_lock_over_span: bar_lock_in(&poses, &over_span, seq.beats_per_bar, seq.style),
    }
}

/// The dataset's styles, each with its beats a bar.
fn dataset_styles() -> Vec<(Style, usize)> {
    Style::DATASET
        .iter()
        .map(|&s| (s, s.default_beats_per_bar()))
        .collect()
}

/// One song's line: the classifier's picks for it left out (at its own
/// tempo and at each of `others`) within its metre, the rules' pick and its
/// tempos.
fn line(song: &LeftOut, rules: Style, t: &Tempos, others: &[f64]) -> Line {
    let offered = dataset_styles();
    let pick = |rate: f64| -> Option<Guess> {
        let guesses = song.at(rate)?.to_vec();
        metre_weighted(guesses, &offered, t.metre).first().copied()
    };
    Line {
        song: song.name.clone(),
        style: song.style,
        metre: t.metre.map(|m| m.beats_per_bar()),
        metre_confidence: t.metre.map(|m| m.confidence),
        learned: pick(1.0).map(|g| g.style),
        probability: pick(1.0).map(|g| g.probability),
        learned_played_at: others
            .iter()
            .map(|&played_at| PlayedAt {
                played_at,
                learned: pick(played_at).map(|g| g.style),
            })
            .collect(),
        rules,
        tempo: t.tracker,
        dance_tempo: t.dance,
        beats_per_bar: t.beats_per_bar,
        dancers_bar: t.dancers_bar,
        dance_beats_a_bar: t.dancers_bar.and_then(|p| beats_a_repeat(p, t.dance)),
        tracker_beats_a_bar: t.dancers_bar.and_then(|p| beats_a_repeat(p, t.tracked)),
        bar_lock: t.bar_lock,
        bar_lock_over_span: t.bar_lock_over_span,
    }
}

/// The classifier's picks against the danced styles.
fn learned_confusion(lines: &[Line]) -> Confusion {
    Confusion::of(
        &lines
            .iter()
            .filter_map(|l| Some((l.style, l.learned?)))
            .collect::<Vec<_>>(),
    )
}

/// The rules' picks against the danced styles.
fn rules_confusion(lines: &[Line]) -> Confusion {
    Confusion::of(&lines.iter().map(|l| (l.style, l.rules)).collect::<Vec<_>>())
}

impl Report {
    /// The report of `lines`, the songs also played at the tempos `others`.
    fn of(lines: Vec<Line>, others: &[f64]) -> Report {
        let learned_right_played_at = others
            .iter()
            .enumerate()
            .map(|(i, &played_at)| RightAt {
                played_at,
                right: lines
                    .iter()
                    .filter(|l| l.learned_played_at[i].learned == Some(l.style))
                    .count(),
            })
            .collect();
        let (locked, mean_phases) = waltz_phases(&lines, |l| l.bar_lock);
        let (spread_locked, spread_phases) = waltz_phases(&lines, |l| l.bar_lock_over_span);
        Report {
            learned_right: learned_confusion(&lines).right(),
            learned_right_played_at,
            rules_right: rules_confusion(&lines).right(),
            metre_right: lines
                .iter()
                .filter(|l| l.metre == Some(l.beats_per_bar))
                .count(),
            calibration: Calibration::of(&lines),
            dance_tempo_agrees: lines.iter().filter(|l| l.dance_tempo_agrees()).count(),
            tracker_tempo_agrees: lines.iter().filter(|l| l.tracker_tempo_agrees()).count(),
            waltzes_keep_to_their_bars: locked,
            waltzes_mean_phases: mean_phases,
            waltzes_keep_to_their_bars_over_span: spread_locked,
            waltzes_mean_phases_over_span: spread_phases,
            songs: lines,
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = motion::dataset_dir(args.data.as_deref());
    let names = motion::dataset::sequence_names(&dir)?;
    anyhow::ensure!(!names.is_empty(), "{}: no dance sequences", dir.display());
    let mut table = Vec::with_capacity(names.len() * songs::PLAYED_AT.len());
    let mut by_rules = Vec::with_capacity(names.len());
    let mut tempos = Vec::with_capacity(names.len());
    for name in &names {
        let seq = motion::load_sequence(&dir, name)?;
        let (_, analysis) = analyze_file(&seq.audio)?;
        let heard = metre(&analysis);
        by_rules.push(rules::choose(&count(&analysis, heard, None)).style);
        let danced = count(&analysis, heard, Some(seq.style));
        tempos.push(tempos_of(&seq, &analysis, &danced));
        table.extend(songs::rows(
            name,
            seq.style,
            &rhythm::mean_tempogram(&analysis.tempogram),
        ));
    }
    if let Some(path) = &args.write {
        let bytes = songs::write(&table)?;
        crate::output::write_atomically(path, &bytes)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let others: Vec<f64> = songs::PLAYED_AT.into_iter().filter(|&r| r != 1.0).collect();
    let lines = songs::leave_one_out(&table)
        .iter()
        .zip(&by_rules)
        .zip(&tempos)
        .map(|((song, &rules), t)| line(song, rules, t, &others))
        .collect();
    let report = Report::of(lines, &others);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_tables(&report);
    }
    Ok(())
}

/// Prints `report` as the command's tables.
fn print_tables(report: &Report) {
    let lines = &report.songs;
    println!(
        "{:<14} {:<8} {:<11} {:<16} {:<8} {:>7} {:>7} {:>13} {:>13}",
        "song",
        "danced",
        "metre (p)",
        "learned (p)",
        "rules",
        "tracker",
        "danced",
        "dancers' bar",
        "beats in it"
    );
    let count = |n: Option<usize>| n.map_or("-".to_string(), |n| n.to_string());
    for l in lines {
        let learned = match (l.learned, l.probability) {
            (Some(s), Some(p)) => format!("{s} ({p:.2})"),
            _ => "-".to_string(),
        };
        let bar = l
            .dancers_bar
            .map_or("-".to_string(), |b| format!("{b:.2} s"));
        let metre = match (l.metre, l.metre_confidence) {
            (Some(m), Some(p)) => format!("{m} ({p:.2})"),
            _ => "-".to_string(),
        };
        println!(
            "{:<14} {:<8} {:<11} {:<16} {:<8} {:>7.1} {:>7.1} {:>13} {:>13} {:>12.2}",
            l.song,
            l.style.name(),
            metre,
            learned,
            l.rules.name(),
            l.tempo,
            l.dance_tempo,
            bar,
            format!(
                "{} / {}",
                count(l.tracker_beats_a_bar),
                count(l.dance_beats_a_bar)
            ),
            l.bar_lock.r
        );
    }
    let waltz_count = lines.iter().filter(|l| l.style == Style::WALTZ).count();
    println!(
        "\nbeats in it: how many beats of the tracker's / the dance tempo the dancers' bar spans; it is the style's bar at the dance tempo on {} of {} songs, at the tracker's on {}",
        report.dance_tempo_agrees,
        lines.len(),
        report.tracker_tempo_agrees
    );
    println!(
        "bar lock R: how well the dancers' bar events (a waltz's hips low, the others' foot plants) keep to the bars found in the music; {} of {waltz_count} waltzes at R {KEEPS_TO_THE_BAR} or more, their mean phases agreeing with R {:.2} (circular spread {:.3} of a bar)",
        report.waltzes_keep_to_their_bars,
        report.waltzes_mean_phases.r,
        report.waltzes_mean_phases.spread()
    );
    println!(
        "the same, each capture's frames spread over the span of its song its config gives: {} of {waltz_count} waltzes, their mean phases agreeing with R {:.2} (spread {:.3})",
        report.waltzes_keep_to_their_bars_over_span,
        report.waltzes_mean_phases_over_span.r,
        report.waltzes_mean_phases_over_span.spread()
    );
    println!(
        "\nmetre heard: the style's on {} of {} songs",
        report.metre_right,
        lines.len()
    );
    let learned = learned_confusion(lines);
    println!(
        "\nlearned, each song left out of its own training, within the metre heard: {} of {} right\n\n{}",
        learned.right(),
        learned.total(),
        learned.markdown()
    );
    let c = &report.calibration;
    let wrong: Vec<String> = c.wrong_at.iter().map(|p| format!("{p:.2}")).collect();
    println!(
        "calibration: {} of {} songs picked at {SURE_PICK} or more are right; the wrong picks were called at {}",
        c.called_sure_right,
        c.called_sure,
        if wrong.is_empty() {
            "-".to_string()
        } else {
            wrong.join(", ")
        }
    );
    for r in &report.learned_right_played_at {
        println!(
            "the same songs played {:.0} % {}: {} of {} right",
            (r.played_at - 1.0).abs() * 100.0,
            if r.played_at < 1.0 {
                "slower"
            } else {
                "faster"
            },
            r.right,
            lines.len()
        );
    }
    let rules = rules_confusion(lines);
    println!(
        "\nrules (tempo and metre; no training): {} of {} right\n\n{}",
        rules.right(),
        rules.total(),
        rules.markdown()
    );
}
