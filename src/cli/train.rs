//! `dance2gltf train`: trains one of the paper's three models on the dataset
//! and writes a model file (built with the `train` feature).

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::model::train::{self, Options, Progress};
use crate::model::{ModelConfig, Variant};
use crate::motion::{self, Style};

/// Arguments of `dance2gltf train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Styles to learn: all (every style the data has), one style, or
    /// several separated by commas; a model of more than one is conditioned
    /// on style, and holds up to four.
    #[arg(long, default_value = "all")]
    pub style: String,
    /// Model: lstm, ae (autoencoder) or ae-mask (autoencoder with masking).
    #[arg(long, default_value = "ae-mask")]
    pub variant: String,
    /// Training steps to reach (a resumed run counts the checkpoint's).
    #[arg(long, default_value_t = 2000)]
    pub steps: usize,
    /// The model file to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Seed of the run: the same seed gives the same weights.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frames per training window.
    #[arg(long)]
    pub window: Option<usize>,
    /// Units of the motion predictor's layers (default: 64, as in the
    /// shipped model).
    #[arg(long)]
    pub hidden: Option<usize>,
    /// Weight of the dynamics term added to the paper's loss (0: the
    /// paper's loss alone).
    #[arg(long, default_value_t = crate::model::config::DYNAMICS_WEIGHT)]
    pub dynamics: f32,
    /// Draw training windows style by style (each style in proportion to
    /// the square root of its frames) instead of uniformly over all frames.
    #[arg(long)]
    pub balance_styles: bool,
    /// Checkpoint folder (default: FILE.ckpt beside the model file).
    #[arg(long, value_name = "DIR")]
    pub checkpoint: Option<PathBuf>,
    /// Steps between checkpoints.
    #[arg(long, default_value_t = 250)]
    pub checkpoint_every: usize,
    /// Steps between validation measurements.
    #[arg(long, default_value_t = 250)]
    pub validate_every: usize,
    /// Carry on from the checkpoint if there is one.
    #[arg(long)]
    pub resume: bool,
    /// Write the loss curve to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub curve: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let styles = match args.style.as_str() {
        "all" => Vec::new(),
        names => names
            .split(',')
            .map(|name| Style::new(name.trim()))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let variant = Variant::from_name(&args.variant).with_context(|| {
        format!(
            "unknown variant {:?}: use lstm, ae or ae-mask",
            args.variant
        )
    })?;
    let mut config = ModelConfig::new(variant);
    if let Some(w) = args.window {
        config.window = w;
    }
    if let Some(h) = args.hidden {
        config.hidden = h;
    }
    config.dynamics = args.dynamics;
    config.balance_styles = args.balance_styles;
    config.check()?;
    let checkpoint = args.checkpoint.unwrap_or_else(|| {
        let mut name = args.out.clone().into_os_string();
        name.push(".ckpt");
        PathBuf::from(name)
    });
    let options = Options {
        data: motion::dataset_dir(args.data.as_deref()),
        styles,
        config,
        steps: args.steps,
        seed: args.seed,
        out: args.out,
        checkpoint,
        checkpoint_every: args.checkpoint_every,
        validate_every: args.validate_every,
        resume: args.resume,
        curve: args.curve,
    };
    let bar = progress_bar(args.quiet, options.steps);
    let summary = train::run(&options, &mut |p| report(&bar, p))?;
    bar.finish();
    println!(
        "trained {} ({}) to step {} in {:.0} s ({:.0} s of training steps, {:.2} steps/s); wrote {}",
        variant.name(),
        summary
            .styles
            .iter()
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", "),
        summary.steps,
        summary.seconds,
        summary.train_seconds,
        summary.steps_run as f64 / summary.train_seconds.max(1e-9),
        options.out.display()
    );
    if let Some(last) = summary.curve.last() {
        println!("final loss {:.4} (pred {:.4})", last.loss, last.pred);
    }
    if summary.report.songs.is_empty() {
        println!(
            "no validation songs among the data's (the split names the paper's sequences): validation report empty"
        );
    } else {
        print!("validation (seed 0):\n{}", summary.report.table());
        println!(
            "lowest generated/real joint speed over the songs: {:.0}% (no collapse needs 60%)",
            100.0 * summary.report.min_speed_ratio()
        );
    }
    Ok(())
}

/// A bar over the training steps on a terminal; hidden with `--quiet` or
/// without a terminal, where [`report`] prints a line at each checkpoint
/// instead.
fn progress_bar(quiet: bool, steps: usize) -> ProgressBar {
    let target = if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(steps as u64), target);
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} {per_sec} eta {eta} {msg}",
    )
    .map(|s| s.progress_chars("=> "));
    if let Ok(style) = style {
        bar.set_style(style);
    }
    bar
}

/// Shows a step of the run: on the bar, or as a line at each checkpoint
/// when there is no bar to draw (a log file).
fn report(bar: &ProgressBar, p: &Progress) {
    let val = p.validation_cm.map_or("-".into(), |v| format!("{v:.1} cm"));
    if bar.position() == 0 && p.first_step > 0 {
        bar.set_position(p.first_step as u64);
        bar.reset_eta();
    }
    bar.set_position(p.step as u64);
    let dynamics = p
        .losses
        .dynamics
        .map_or(String::new(), |d| format!(" dyn {d:.4}"));
    bar.set_message(format!(
        "loss {:.4} (pred {:.4}{dynamics}) val {val}",
        p.losses.total, p.losses.pred
    ));
    if p.checkpoint && bar.is_hidden() {
        let rate = (p.step - p.first_step) as f64 / p.seconds.max(1e-9);
        let left = (p.steps - p.step) as f64 / rate.max(1e-9);
        eprintln!(
            "step {}/{}: loss {:.4} (pred {:.4}) val {val}, {rate:.2} steps/s, {left:.0} s left; checkpoint written",
            p.step, p.steps, p.losses.total, p.losses.pred
        );
    }
}
