//! Every feature against librosa 0.11 on songs of the dataset and on a
//! generated song: per-dimension correlation, tempo and beats.

mod common;

use std::path::Path;

use common::{librosa_reference, pearson, read_npy};
use dance2gltf::audio;
use dance2gltf::features::{self, Matrix};

/// Smallest per-dimension Pearson correlation accepted.
const MIN_CORRELATION: f64 = 0.99;
/// Smallest beat F-measure accepted.
const MIN_BEAT_F: f64 = 0.95;
/// The beat-matching window: 70 ms, in frames.
const BEAT_WINDOW: f64 = 0.070 * features::FPS;

/// Compares rows of a reference (dims x frames) with our columns (frames x
/// dims); rows where either side is constant are left out. Returns the
/// smallest correlation and how many rows were compared.
fn worst_correlation(name: &str, reference: &[f64], dims: usize, ours: &Matrix) -> (f64, usize) {
    worst_correlation_over(name, reference, dims, ours, &vec![true; ours.rows()])
}

/// As [`worst_correlation`], over the frames where `keep` is true.
fn worst_correlation_over(
    name: &str,
    reference: &[f64],
    dims: usize,
    ours: &Matrix,
    keep: &[bool],
) -> (f64, usize) {
    let frames = reference.len() / dims;
    assert_eq!(
        frames,
        ours.rows(),
        "{name}: frame count differs from librosa's"
    );
    assert_eq!(
        dims,
        ours.cols(),
        "{name}: dimension count differs from librosa's"
    );
    let mut worst = (f64::INFINITY, usize::MAX);
    let mut compared = 0;
    for d in 0..dims {
        let r: Vec<f64> = (0..frames)
            .filter(|&t| keep[t])
            .map(|t| reference[d * frames + t])
            .collect();
        let o: Vec<f64> = (0..frames)
            .filter(|&t| keep[t])
            .map(|t| f64::from(ours.get(t, d)))
            .collect();
        let constant = |v: &[f64]| v.iter().all(|&x| (x - v[0]).abs() < 1e-9);
        if constant(&r) || constant(&o) {
            continue;
        }
        compared += 1;
        let c = pearson(&r, &o);
        if c < worst.0 || c.is_nan() {
            worst = (c, d);
        }
    }
    println!(
        "{name}: min correlation {:.5} (dimension {}) over {compared} of {dims}",
        worst.0, worst.1
    );
    assert!(
        worst.0 >= MIN_CORRELATION,
        "{name}: dimension {} correlates only {:.5} with librosa",
        worst.1,
        worst.0
    );
    (worst.0, compared)
}

fn beat_f_measure(reference: &[usize], ours: &[usize]) -> f64 {
    let mut used = vec![false; ours.len()];
    let mut matched = 0;
    for &r in reference {
        let hit = (0..ours.len())
            .filter(|&j| !used[j] && (ours[j] as f64 - r as f64).abs() <= BEAT_WINDOW)
            .min_by_key(|&j| ours[j].abs_diff(r));
        if let Some(j) = hit {
            used[j] = true;
            matched += 1;
        }
    }
    if reference.is_empty() || ours.is_empty() {
        return if reference.len() == ours.len() {
            1.0
        } else {
            0.0
        };
    }
    let (p, r) = (
        matched as f64 / ours.len() as f64,
        matched as f64 / reference.len() as f64,
    );
    if p + r == 0.0 {
        0.0
    } else {
        2.0 * p * r / (p + r)
    }
}

fn compare_with_librosa(song: &Path) {
    let reference = librosa_reference(song);
    let load = |name: &str| read_npy(&reference.join(format!("{name}.npy")));
    let audio = audio::load(song).expect("decode");
    let (y_shape, _) = load("y");
    assert_eq!(
        y_shape[0] as usize,
        audio.samples.len(),
        "resampled length differs from librosa.load"
    );
    let ours = features::analyze(&audio).expect("analyse");

    let mfcc = load("mfcc").1;
    worst_correlation("mfcc", &mfcc, 20, &ours.mfcc);
    worst_correlation("mfcc delta", &load("delta").1, 20, &ours.mfcc_delta);
    // Chroma is each frame divided by its largest pitch class, so it is
    // undefined in silence: there, librosa blows the tail of its longest
    // kernels (-140 dB) up to full scale. Frames that librosa's own mel
    // spectrogram sees as silent (MFCC 0 at its floor) are left out.
    let frames = ours.frames();
    let floor = mfcc[..frames].iter().cloned().fold(f64::INFINITY, f64::min);
    let audible: Vec<bool> = mfcc[..frames].iter().map(|&c0| c0 > floor + 1e-3).collect();
    println!(
        "chroma: {} silent frames left out",
        audible.iter().filter(|&&a| !a).count()
    );
    worst_correlation_over("chroma_cqt", &load("chroma").1, 12, &ours.chroma, &audible);
    let onset = Matrix::from_vec(ours.onset.len(), 1, ours.onset.clone());
    worst_correlation("onset strength", &load("onset").1, 1, &onset);
    let (_, compared) = worst_correlation("tempogram", &load("tempogram").1, 384, &ours.tempogram);
    assert!(
        compared >= 370,
        "only {compared} tempogram lags were comparable"
    );

    let tempo = load("tempo").1[0];
    println!("tempo: librosa {tempo:.2}, ours {:.2}", ours.tempo);
    assert!(
        (tempo - ours.tempo).abs() < 1e-6,
        "tempo {} differs from librosa's {tempo}",
        ours.tempo
    );
    let beats: Vec<usize> = load("beats").1.into_iter().map(|b| b as usize).collect();
    let f = beat_f_measure(&beats, &ours.beats);
    println!(
        "beats: librosa {}, ours {}, F-measure {f:.4}",
        beats.len(),
        ours.beats.len()
    );
    assert!(f >= MIN_BEAT_F, "beat F-measure {f:.4} against librosa");
}

#[test]
fn cha_cha_song_matches_librosa() {
    compare_with_librosa(&common::dataset_song("DANCE_C_2"));
}

#[test]
fn rumba_song_matches_librosa() {
    compare_with_librosa(&common::dataset_song("DANCE_R_3"));
}

#[test]
fn waltz_song_matches_librosa() {
    compare_with_librosa(&common::dataset_song("DANCE_W_1"));
}

#[test]
fn generated_song_matches_librosa() {
    let song = common::scratch("generated").join("tune_125bpm.wav");
    common::write_tune(&song, &audio::synth::Tune::default(), 2);
    compare_with_librosa(&song);
}

#[test]
fn beat_f_measure_counts_each_beat_once() {
    assert_eq!(beat_f_measure(&[10, 20, 30], &[10, 20, 30]), 1.0);
    assert!((beat_f_measure(&[10, 20, 30], &[10, 11, 12]) - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(beat_f_measure(&[10], &[40]), 0.0);
}
