//! The evaluation's files: the Markdown report ([`super::markdown`]) and its
//! PNG figures ([`super::plot`]), rendered but not written, with the
//! report's links relative to its own folder.

use std::path::{Component, Path, PathBuf};

use super::markdown;
use super::plot::{self, PlotError};
use super::quality::MotionQuality;
use super::results::Evaluation;
use super::seeds::Seeds;

/// Seconds of each song the speed-over-time figures show.
pub const CURVE_SECONDS: f64 = 20.0;

/// Stick figures a row of a contact sheet, from a third into the song.
pub const SHEET_FIGURES: usize = 8;

/// Frames from one figure of a contact sheet to the next: 1 s.
pub const SHEET_STEP: usize = 25;

/// One number of a dance's quality, as the per-song bar charts plot it.
type Measure = fn(&MotionQuality) -> f64;

/// Where the report and its figures go.
pub struct Layout<'a> {
    /// The folder of the figures.
    pub figures: &'a Path,
    /// The Markdown report.
    pub report: &'a Path,
}

/// The report's and the figures' paths and bytes, the report last.
///
/// `command` is the command line that made the evaluation, `about` one
/// sentence per method, `seeds` the methods at every seed it was run at
/// (the figures are `eval`'s).
pub fn render(
    eval: &Evaluation,
    layout: &Layout,
    command: &str,
    about: &[String],
    seeds: Option<&Seeds>,
) -> Result<Vec<(PathBuf, Vec<u8>)>, PlotError> {
    let names: Vec<String> = eval
        .songs
        .iter()
        .map(|s| s.name.replace("DANCE_", ""))
        .collect();
    let bars: [(&str, &str, Measure); 2] = [
        ("bas.png", "Beat alignment score (Bailando) per song", |q| {
            q.bas_bailando
        }),
        (
            "speed.png",
            "Joint speed relative to the pelvis (cm/s) per song",
            |q| q.joint_speed_cm_s,
        ),
    ];
    // The figures show the real dances and the two engines.
    let shown = eval.methods.len().min(2);
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (file, title, value) in bars {
        let mut columns: Vec<(String, Vec<f64>)> = vec![(
            "real".into(),
            eval.songs.iter().map(|s| value(&s.real)).collect(),
        )];
        for k in 0..shown {
            columns.push((
                eval.methods[k].name.clone(),
                eval.songs
                    .iter()
                    .map(|s| value(&s.methods[k].quality))
                    .collect(),
            ));
        }
        let series: Vec<plot::Series> = columns
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        let png = plot::song_bars(file, title, &names, &series)?;
        files.push((layout.figures.join(file), png));
    }
    let mut curves = Vec::new();
    for c in &eval.curves {
        let file = format!("speed-{}.png", c.name);
        let mut series: Vec<plot::Series> = vec![("real", c.real.as_slice())];
        for k in 0..shown {
            series.push((eval.methods[k].name.as_str(), c.methods[k].as_slice()));
        }
        let png = plot::speed_over_time(&file, &c.name, &series, &c.beats, CURVE_SECONDS)?;
        files.push((layout.figures.join(&file), png));
        curves.push((c.name.clone(), file));
    }
    let mut sheets = Vec::new();
    for sheet in &eval.sheets {
        let file = format!("sheet-{}.png", sheet.name);
        let start = sheet.real.len().min(sheet.generated.len()) / 3;
        let frames: Vec<usize> = (0..SHEET_FIGURES).map(|k| start + k * SHEET_STEP).collect();
        let title = format!(
            "{}: {} (above) and the real dance (below), every {:.0} s",
            sheet.name,
            sheet.method,
            SHEET_STEP as f64 / crate::features::FPS
        );
        let rows = [
            (sheet.method.as_str(), sheet.generated.as_slice()),
            ("real", sheet.real.as_slice()),
        ];
        let png = plot::contact_sheet(&file, &title, &rows, &frames)?;
        files.push((layout.figures.join(&file), png));
        sheets.push((sheet.name.clone(), file));
    }
    let report_dir = match layout.report.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let folder = relative(report_dir, layout.figures);
    let figures = markdown::Figures {
        bas: link(&folder, "bas.png"),
        speed: link(&folder, "speed.png"),
        curves: curves
            .into_iter()
            .map(|(name, file)| (name, link(&folder, &file)))
            .collect(),
        curve_seconds: CURVE_SECONDS,
        sheets: sheets
            .into_iter()
            .map(|(name, file)| (name, link(&folder, &file)))
            .collect(),
    };
    let report = markdown::render(eval, &figures, command, about, seeds);
    files.push((layout.report.to_path_buf(), report.into_bytes()));
    Ok(files)
}

/// The path of `target` relative to the folder `base` (both existing).
fn relative(base: &Path, target: &Path) -> PathBuf {
    let (Ok(base), Ok(target)) = (base.canonicalize(), target.canonicalize()) else {
        return target.to_path_buf();
    };
    let b: Vec<Component> = base.components().collect();
    let t: Vec<Component> = target.components().collect();
    let common = b.iter().zip(&t).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out
}

/// A link to a file in `folder` (relative to the report's folder), as
/// Markdown wants it: forward slashes.
fn link(folder: &Path, file: &str) -> String {
    let path = folder.join(file);
    path.to_string_lossy().replace('\\', "/")
}
