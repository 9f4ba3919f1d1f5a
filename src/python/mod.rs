//! The `dance2gltf` Python module (the `python` feature, built with
//! maturin): a thin front end over [`crate::features`] and
//! [`crate::pipeline`].
//!
//! - `analyze(path)`: the music features as numpy arrays, with tempo and
//!   beats;
//! - `synthesize(path, style="auto", seed=0, fps=25, ..., foot_lock=True)`:
//!   a [`Dance`] ([`dance::PyDance`]) with its joints, rotations, foot
//!   contacts and file writers;
//! - `plan_batch(inputs, out_dir, format="glb")`: the songs of folders and
//!   lists and where their dances go, as `dance2gltf batch` has them
//!   ([`batch`]);
//! - `map_bones(names, preset="auto")`: a rig's bone names mapped onto
//!   our bones by the core's presets ([`rig`]);
//! - the tables front ends offer: `STYLES`, `FRAME_RATES`, `ENGINES` (with
//!   `ENGINE_DESCRIPTIONS`), `SONG_EXTENSIONS` (every format the audio stage
//!   decodes), `BONES`, `BONE_PRESETS`, `LOOP_BARS`, `ROOT_MOTIONS` (with
//!   `ROOT_MOTION_DESCRIPTIONS`);
//! - `BatchFolder(out_dir)`: a batch's output folder, locked, with the
//!   dances written into it and its summary table ([`batch_folder`]).
//!
//! Every call releases the GIL while it works, and every failure is an
//! ordinary Python exception ([`errors`]), never a panic. The module keeps
//! one [`Session`] for the process, so a process that dances many songs
//! (a Ray worker) reads the model once a style.

mod arrays;
mod batch;
mod batch_folder;
mod character;
mod dance;
mod errors;
mod rig;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::choreo::Library;
use crate::features::{FPS, Matrix, analyze_file};
use crate::model::ModelFile;
use crate::motion::Style;
use crate::pipeline::{Engine, Options, Plan, Session, Stage};
use crate::retarget::travel::Travel;
use dance::PyDance;
use errors::{from_dance, from_library, from_model, from_song, run_detached};

/// The Python module `dance2gltf`.
#[pymodule]
fn dance2gltf(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STYLES", Style::DATASET.map(Style::name).to_vec())?;
    m.add("FRAME_RATES", crate::export::resample::FRAME_RATES.to_vec())?;
    m.add("STAGES", Stage::ALL.map(Stage::label).to_vec())?;
    m.add("ENGINES", Engine::names())?;
    m.add("DEFAULT_ENGINE", Engine::default().name())?;
    m.add(
        "ENGINE_DESCRIPTIONS",
        <Engine as strum::IntoEnumIterator>::iter()
            .map(|e| (e.name(), e.description()))
            .collect::<std::collections::BTreeMap<_, _>>(),
    )?;
    m.add("LOOP_BARS", crate::choreo::cycle::BARS.to_vec())?;
    // A plan's beat times are frames of the danced music at this rate.
    m.add("PLAN_FPS", crate::features::FPS)?;
    m.add("ROOT_MOTIONS", Travel::names())?;
    m.add(
        "ROOT_MOTION_DESCRIPTIONS",
        <Travel as strum::IntoEnumIterator>::iter()
            .map(|t| (t.name(), t.description()))
            .collect::<std::collections::BTreeMap<_, _>>(),
    )?;
    rig::register(m)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(read_plan, m)?)?;
    m.add_function(wrap_pyfunction!(styles, m)?)?;
    m.add_function(wrap_pyfunction!(batch::plan_batch, m)?)?;
    m.add("SUMMARY_COLUMNS", crate::batch::COLUMNS.to_vec())?;
    m.add("SONG_EXTENSIONS", crate::batch::SONG_EXTENSIONS.to_vec())?;
    m.add_class::<PyDance>()?;
    m.add_class::<batch_folder::PyBatchFolder>()?;
    Ok(())
}

/// Analyses a song file (WAV, MP3, FLAC, OGG/Vorbis, AAC in MP4).
///
/// Returns a dict of the features at 25 frames per second: ``mfcc``
/// (frames x 20), ``mfcc_delta`` (frames x 20), ``chroma`` (frames x 12),
/// ``onset`` (frames), ``tempogram`` (frames x 384), ``temporal``
/// (frames x 3) as float32 arrays; ``beats`` (beat frames, int64),
/// ``tempo`` (BPM), ``tuning``, ``duration`` (seconds) and ``fps``.
///
/// Raises FileNotFoundError for a missing file, OSError for an unreadable
/// one and ValueError for audio that cannot be decoded or analysed.
#[pyfunction]
fn analyze<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (_, a) = run_detached(py, || analyze_file(&path).map_err(from_song))?;
    let out = PyDict::new(py);
    out.set_item("mfcc", matrix(py, &a.mfcc)?)?;
    out.set_item("mfcc_delta", matrix(py, &a.mfcc_delta)?)?;
    out.set_item("chroma", matrix(py, &a.chroma)?)?;
    out.set_item("onset", PyArray1::from_vec(py, a.onset))?;
    out.set_item("tempogram", matrix(py, &a.tempogram)?)?;
    out.set_item("temporal", matrix(py, &a.temporal)?)?;
    let beats: Vec<i64> = a.beats.iter().map(|&b| b as i64).collect();
    out.set_item("beats", PyArray1::from_vec(py, beats))?;
    out.set_item("tempo", a.tempo)?;
    out.set_item("tuning", a.tuning)?;
    out.set_item("duration", a.duration)?;
    out.set_item("fps", FPS)?;
    Ok(out)
}

/// Dances a song: analyses it, picks a style (``"auto"``: from its tempo and
/// metre) unless one is given (the built-in ``waltz``, ``tango``,
/// ``cha-cha``, ``rumba``, or one a model of one's own offers: ``styles``),
/// dances it with ``seed`` and retargets the dance onto an
/// armature at ``fps`` frames per second (24, 25, 30 or 60). ``start`` and
/// ``duration`` (seconds) pick a part of the song. ``engine`` is
/// ``"choreo"`` (bars of captured dances composed to the song's bars,
/// guided by the model) or ``"model"`` (the model's own dance). With
/// ``foot_lock`` (the default) the feet are held in place while they stand
/// on the floor; ``foot_lock=False`` leaves them as the dance moves them.
///
/// ``progress``, if given, is called as each stage starts with the stage's
/// index, the number of stages and what it does.
///
/// ``model`` and ``library`` name a model file (``dance2gltf train``) and a
/// unit library (``dance2gltf build-library``) to dance with in place of
/// the built-in ones; the library must have been built with the model.
///
/// For games: ``loop`` (2, 4, 8, 16 or 32) makes a loop of that many whole
/// bars from the downbeat nearest ``start``, ending where it began (see
/// ``Dance.loop`` and ``Dance.save_loop_music``); ``root_motion`` is
/// ``"hips"`` (the travel on the hips, as danced), ``"root"`` (a root bone
/// at the floor carries it in the files written) or ``"in-place"``;
/// ``clip_name`` names the animation (default: the song's title and style,
/// ``-loop`` at the end of a loop's).
///
/// Bar by bar: ``plan`` (JSON text, as ``Dance.plan`` or ``read_plan``
/// gives it) dances that plan (the same plan gives the same dance; it fixes
/// the style and the part of the song); ``again`` (bars as ``"17-20"`` or
/// ``"3,9-12"``, from 1) dances those bars of it again, ``keep`` all but
/// those; ``seed`` is then the seed of the bars danced again (default: one
/// past the plan's largest; otherwise 0).
///
/// Raises FileNotFoundError for a missing file, OSError for an unreadable
/// one, ValueError for audio that cannot be danced, a model or library
/// that cannot be used, or bad options.
#[pyfunction]
#[pyo3(signature = (path, style = "auto", seed = None, fps = 25, start = 0.0, duration = None, progress = None, engine = "choreo", foot_lock = true, model = None, library = None, r#loop = None, root_motion = "hips", clip_name = None, plan = None, again = None, keep = None))]
#[allow(clippy::too_many_arguments)]
fn synthesize(
    py: Python<'_>,
    path: PathBuf,
    style: &str,
    seed: Option<i128>,
    fps: i64,
    start: f64,
    duration: Option<f64>,
    progress: Option<Py<PyAny>>,
    engine: &str,
    foot_lock: bool,
    model: Option<PathBuf>,
    library: Option<PathBuf>,
    r#loop: Option<usize>,
    root_motion: &str,
    clip_name: Option<String>,
    plan: Option<&str>,
    again: Option<&str>,
    keep: Option<&str>,
) -> PyResult<PyDance> {
    if plan.is_none() && (again.is_some() || keep.is_some()) {
        return Err(PyValueError::new_err(
            "again and keep name bars of a plan: give plan too",
        ));
    }
    let plan = plan
        .map(|text| {
            let value = serde_json::from_str(text)
                .map_err(|e| PyValueError::new_err(format!("the plan is not JSON: {e}")))?;
            let plan = Plan::from_value(value)
                .map_err(|e| PyValueError::new_err(format!("not a dance plan: {e}")))?;
            plan.again(again, keep, ["again=", "keep="])
                .map_err(PyValueError::new_err)
        })
        .transpose()?;
    let seed = match (seed, &plan) {
        (Some(seed), _) => u64::try_from(seed)
            .map_err(|_| PyValueError::new_err("seed must be an integer from 0 to 2**64 - 1"))?,
        (None, Some(plan)) => crate::choreo::plan::next_seed(&plan.bars),
        (None, None) => 0,
    };
    let options = Options {
        style: parse_style(style)?,
        seed,
        fps: u32::try_from(fps)
            .map_err(|_| PyValueError::new_err("fps must be one of 24, 25, 30 or 60"))?,
        start,
        duration,
        engine: engine.parse().map_err(|_| {
            PyValueError::new_err(format!(
                "unknown engine {engine:?}: use {}",
                Engine::names().join(" or ")
            ))
        })?,
        foot_lock,
        loop_bars: r#loop,
        travel: root_motion.parse().map_err(|_| {
            PyValueError::new_err(format!(
                "unknown root_motion {root_motion:?}: use {}",
                Travel::names().join(", ")
            ))
        })?,
        clip_name,
        plan,
    };
    let dance = run_detached(py, || {
        with_session(model.as_deref(), library.as_deref(), |session| {
            session
                .dance(&path, &options, &mut |stage| {
                    if let Some(callback) = &progress {
                        report(callback, stage);
                    }
                })
                .map_err(from_dance)
        })
    })?;
    Ok(PyDance::new(dance))
}

/// The plan a file holds, as JSON text (what ``Dance.plan`` gives and
/// ``synthesize(plan=)`` takes): a plan file (``dance2gltf SONG
/// --plan-out``) or a ``.glb``/``.gltf`` we wrote, which carries its own.
///
/// Raises FileNotFoundError or OSError for a file that cannot be read,
/// ValueError for one that holds no plan.
#[pyfunction]
fn read_plan(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let plan = run_detached(py, || {
        Plan::read(&path).map_err(|e| match &e {
            crate::pipeline::plan::PlanFileError::Read { source, .. }
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                pyo3::exceptions::PyFileNotFoundError::new_err(e.to_string())
            }
            crate::pipeline::plan::PlanFileError::Read { .. } => {
                pyo3::exceptions::PyOSError::new_err(e.to_string())
            }
            crate::pipeline::plan::PlanFileError::NotAPlan { .. } => {
                PyValueError::new_err(e.to_string())
            }
        })
    })?;
    Ok(plan.to_json())
}

/// The styles ``synthesize`` can dance with ``engine``: those of the model,
/// and for ``"choreo"`` those the unit library also has units of.
/// ``model`` and ``library`` name files of one's own as for ``synthesize``
/// (default: the built-in ones, whose styles are ``STYLES``).
///
/// Raises FileNotFoundError, OSError or ValueError for a model or library
/// that cannot be read, and ValueError for an unknown engine.
#[pyfunction]
#[pyo3(signature = (model = None, library = None, engine = "choreo"))]
fn styles(
    py: Python<'_>,
    model: Option<PathBuf>,
    library: Option<PathBuf>,
    engine: &str,
) -> PyResult<Vec<String>> {
    let engine: Engine = engine.parse().map_err(|_| {
        PyValueError::new_err(format!(
            "unknown engine {engine:?}: use {}",
            Engine::names().join(" or ")
        ))
    })?;
    run_detached(py, || {
        with_session(model.as_deref(), library.as_deref(), |session| {
            let styles = session.styles(engine).map_err(from_dance)?;
            Ok(styles.iter().map(|s| s.name().to_string()).collect())
        })
    })
}

/// The process's session: the dancers read for the first song of each
/// style, kept for the rest.
fn session() -> &'static Session {
    static SESSION: OnceLock<Session> = OnceLock::new();
    SESSION.get_or_init(Session::new)
}

/// The style a name asks for: `None` for `"auto"`.
fn parse_style(name: &str) -> PyResult<Option<Style>> {
    if name.eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    Style::new(name)
        .map(Some)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Runs `work` with the session for a call: the process's own for the
/// built-in model and library, else one with the files named. The session
/// of the last files named is kept while they are unchanged (same paths,
/// sizes and change times), so an add-on dancing song after song with the
/// same files reads them once.
fn with_session<T>(
    model: Option<&Path>,
    library: Option<&Path>,
    work: impl FnOnce(&Session) -> PyResult<T>,
) -> PyResult<T> {
    if model.is_none() && library.is_none() {
        return work(session());
    }
    type Kept = Option<(Vec<FileStamp>, Arc<Session>)>;
    static KEPT: Mutex<Kept> = Mutex::new(None);
    let key: Vec<FileStamp> = [model, library].into_iter().map(stamp).collect();
    let kept = KEPT
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .as_ref()
        .filter(|(k, _)| *k == key)
        .map(|(_, session)| Arc::clone(session));
    let session = match kept {
        Some(session) => session,
        None => {
            let session = Arc::new(Session::with_files(
                model.map(ModelFile::load).transpose().map_err(from_model)?,
                library
                    .map(Library::load)
                    .transpose()
                    .map_err(from_library)?,
            ));
            *KEPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner()) =
                Some((key, Arc::clone(&session)));
            session
        }
    };
    work(&session)
}

/// A file named for a session, as it is now: its path, size and change
/// time (`None` for no file, or one that cannot be read).
type FileStamp = Option<(PathBuf, u64, Option<std::time::SystemTime>)>;

fn stamp(path: Option<&Path>) -> FileStamp {
    let path = path?;
    let meta = std::fs::metadata(path).ok();
    Some((
        path.to_path_buf(),
        meta.as_ref().map_or(0, |m| m.len()),
        meta.and_then(|m| m.modified().ok()),
    ))
}

/// Calls a progress callback with the GIL held; an exception it raises is
/// reported as unraisable (the work goes on).
fn report(callback: &Py<PyAny>, stage: Stage) {
    let index = Stage::ALL.iter().position(|&s| s == stage).unwrap_or(0);
    Python::attach(|py| {
        if let Err(e) = callback.call1(py, (index, Stage::ALL.len(), stage.label())) {
            e.write_unraisable(py, Some(callback.bind(py)));
        }
    });
}

/// A feature matrix as a frames x dimensions float32 array.
fn matrix<'py>(py: Python<'py>, m: &Matrix) -> PyResult<Bound<'py, PyArray2<f32>>> {
    Ok(
        Array2::from_shape_vec((m.rows(), m.cols()), m.as_slice().to_vec())
            .map_err(errors::internal)?
            .into_pyarray(py),
    )
}
