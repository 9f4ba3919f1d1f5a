//! Helpers shared by the integration tests: where the dataset is, running
//! the librosa reference script, reading .npy files, generated songs, and
//! (in [`dance`]) synthetic dances and readers for our glTF and BVH files.
#![allow(dead_code)]

mod dance;
pub mod rigs;
#[allow(unused_imports)]
pub use dance::*;

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The dataset folder for tests: $DANCE2GLTF_DATA, else the shared dataset
/// beside the repository. Fails when it is missing.
pub fn dataset_dir() -> PathBuf {
    let dir = dance2gltf::motion::dataset_dir(None);
    let dir = if dir.is_relative() {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(dir)
    } else {
        dir
    };
    assert!(
        dir.join("DANCE_W_1").is_dir(),
        "dataset not found at {}: set DANCE2GLTF_DATA to the dataset folder",
        dir.display()
    );
    dir
}

/// The song of one dataset sequence.
pub fn dataset_song(name: &str) -> PathBuf {
    dataset_dir().join(name).join("audio.mp3")
}

/// A scratch folder for this test binary, kept between runs.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// The Python interpreter that has librosa: `DANCE2GLTF_PYTHON`, else
/// `python3`.
pub fn python() -> String {
    std::env::var("DANCE2GLTF_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Runs tests/reference/librosa_features.py on `song` (cached by the
/// script's text and the song's path, size and mtime) and returns the
/// folder of .npy files it wrote.
pub fn librosa_reference(song: &Path) -> PathBuf {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/librosa_features.py");
    let text = std::fs::read_to_string(&script).expect("reference script");
    let meta = std::fs::metadata(song).expect("song for the reference");
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (text, song, meta.len(), meta.modified().ok()).hash(&mut h);
    let out = scratch("librosa").join(format!("{:016x}", h.finish()));
    if out.join("done").exists() {
        return out;
    }
    // One run at a time: librosa's numba functions compile on first use into
    // a cache beside its sources, and two processes compiling the same
    // function at once can leave it corrupt, every later run crashing
    // (tests/setup/librosa.sh warms it on a short clip, which does not
    // reach every function a decoded MP3 does).
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let status = Command::new(python())
        .arg(&script)
        .arg(song)
        .arg(&out)
        .status()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} (set DANCE2GLTF_PYTHON to a Python with librosa 0.11): {e}",
                python()
            )
        });
    assert!(
        status.success(),
        "the librosa reference script failed on {}; does {} have librosa 0.11? (tests/run.sh installs it)",
        song.display(),
        python()
    );
    std::fs::write(out.join("done"), b"").expect("mark reference done");
    out
}

/// Reads an .npy file as f64 values with its shape.
pub fn read_npy(path: &Path) -> (Vec<u64>, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let npy = npyz::NpyFile::new(&bytes[..]).expect("npy header");
    assert!(
        npy.order() == npyz::Order::C,
        "{}: expected C order",
        path.display()
    );
    let shape = npy.shape().to_vec();
    let dtype = npy.dtype();
    let values: Vec<f64> = match dtype.descr().trim_matches('\'') {
        "<f4" => npy
            .into_vec::<f32>()
            .expect("f32 data")
            .into_iter()
            .map(f64::from)
            .collect(),
        "<f8" => npy.into_vec::<f64>().expect("f64 data"),
        "<i8" => npy
            .into_vec::<i64>()
            .expect("i64 data")
            .into_iter()
            .map(|v| v as f64)
            .collect(),
        other => panic!("{}: unexpected dtype {other}", path.display()),
    };
    (shape, values)
}

/// Pearson correlation of two equally long series.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// Writes a generated tune to `path` as a WAV file.
pub fn write_tune(path: &Path, tune: &dance2gltf::audio::synth::Tune, channels: u16) {
    let samples = dance2gltf::audio::synth::synthesize(tune);
    dance2gltf::audio::synth::write_wav(path, &samples, tune.sample_rate, channels)
        .expect("write tune");
}

/// `len` pseudo-random bytes (xorshift from `seed`), for files that are no
/// audio format at all.
pub fn noise_bytes(seed: u64, len: usize) -> Vec<u8> {
    let mut state = seed.max(1);
    (0..len)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 24) as u8
        })
        .collect()
}

/// Runs the dance2gltf binary in `dir`; returns (exit code, stdout,
/// stderr). Asserts that it never panics and that a failure exits with 1
/// and ends with a `dance2gltf: error: ` line.
pub fn run_cli(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let output = Command::new(assert_cmd::cargo::cargo_bin("dance2gltf"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let code = output.status.code().expect("an exit code");
    if code != 0 {
        assert_eq!(code, 1, "{stderr}");
        let last = stderr.lines().last().unwrap_or("");
        assert!(last.starts_with("dance2gltf: error: "), "{stderr}");
    }
    (code, stdout, stderr)
}

/// Where the validator package is: $GLTF_VALIDATOR_DIR, else the default
/// tools folder. Panics with instructions when it is not installed.
pub fn validator_dir() -> PathBuf {
    let dir = std::env::var_os("GLTF_VALIDATOR_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let tools = std::env::var_os("DANCE2GLTF_TOOLS")
                .map(PathBuf::from)
                .unwrap_or_else(|| {
                    PathBuf::from(std::env::var_os("HOME").unwrap_or_default())
                        .join(".cache/dance2gltf")
                });
            tools.join("npm")
        });
    assert!(
        dir.join("node_modules/gltf-validator/package.json")
            .is_file(),
        "the Khronos glTF-Validator is not installed in {}: run tests/setup/gltf_validator.sh \
         and export the GLTF_VALIDATOR_DIR it prints",
        dir.display()
    );
    dir
}

/// The validator's report on one file.
pub fn validate(dir: &Path, file: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/validate_gltf.js");
    let out = Command::new("node")
        .arg(script)
        .arg(file)
        .env("GLTF_VALIDATOR_DIR", dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot run node (is it installed?): {e}"));
    assert!(
        out.status.success(),
        "validator failed on {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("validator report is JSON")
}
