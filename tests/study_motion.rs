//! Checks of the motion stage on the real dataset (`../shared/dataset` beside
//! the crate, or the folder named by `DANCE2GLTF_DATA`). Each test prints the
//! figures it measured (`cargo test --test study_motion -- --nocapture`).

use std::path::PathBuf;
use std::sync::OnceLock;

use dance2gltf::motion::facing::{self, FORWARD};
use dance2gltf::motion::root::{self, Start};
use dance2gltf::motion::split::{self, Part, VALIDATION, VALIDATION_SHARE};
use dance2gltf::motion::spur::{self, THRESHOLD_CM, THRESHOLD_PERCENTILE};
use dance2gltf::motion::stats::{self, Stats};
use dance2gltf::motion::target::{self, DIMS};
use dance2gltf::motion::{self, MotionFeatures, Sequence, Style};
use dance2gltf::skeleton::joint::{
    BONES, HEEL_LEFT, HEEL_RIGHT, JOINTS, POINTS, TOE_LEFT, TOE_RIGHT, WAIST_LEFT, WAIST_RIGHT,
};

fn data_dir() -> PathBuf {
    match std::env::var_os("DANCE2GLTF_DATA") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/dataset")),
    }
}

fn all() -> &'static [Sequence] {
    static ALL: OnceLock<Vec<Sequence>> = OnceLock::new();
    ALL.get_or_init(|| motion::load_all(&data_dir()).expect("dataset loads"))
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f64 {
    (0..3)
        .map(|k| (f64::from(a[k]) - f64::from(b[k])).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn percentile(sorted: &[f32], p: f64) -> f32 {
    sorted[((sorted.len() - 1) as f64 * p / 100.0).round() as usize]
}

#[test]
fn all_sequences_load_with_their_length_and_no_nan() {
    let dir = data_dir();
    let seqs = all();
    assert_eq!(seqs.len(), 40, "sequences in {}", dir.display());
    let mut frames = 0;
    for seq in seqs {
        let text = std::fs::read_to_string(dir.join(&seq.name).join("skeletons.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let length = json["length"].as_u64().unwrap() as usize;
        assert_eq!(seq.frames(), length, "{}", seq.name);
        assert_eq!(seq.center.len(), length, "{}", seq.name);
        assert!(
            seq.start_position + seq.frames() <= seq.end_position,
            "{}",
            seq.name
        );
        assert!(seq.audio.is_file(), "{}", seq.name);
        let world = seq.world_joints();
        assert!(
            world.iter().flatten().flatten().all(|v| v.is_finite()),
            "{}",
            seq.name
        );
        let features = MotionFeatures::new(seq, Some(THRESHOLD_CM));
        assert!(
            features.targets().iter().flatten().all(|v| v.is_finite()),
            "{}",
            seq.name
        );
        frames += length;
    }
    println!("{} sequences, {frames} frames, no NaN", seqs.len());
}

#[test]
fn features_back_to_world_reproduce_the_capture() {
    let mut worst = 0.0f64;
    for seq in all() {
        let features = MotionFeatures::new(seq, None);
        let back = target::world_joints(&features.targets(), features.start);
        let original = seq.world_joints();
        assert_eq!(back.len(), original.len());
        let mut seq_worst = 0.0f64;
        for (b, o) in back.iter().zip(&original) {
            for j in 0..JOINTS {
                seq_worst = seq_worst.max(dist(b[j], o[j]));
            }
        }
        assert!(seq_worst < 0.01, "{}: {seq_worst} cm", seq.name);
        // The hand-direction points come back through the same transforms.
        let path = root::integrate(&features.root, features.start);
        let hands = target::place(&features.points, &path);
        for (h, o) in hands.iter().zip(&original) {
            for p in JOINTS..POINTS {
                assert!(dist(h[p], o[p]) < 0.01, "{} point {p}", seq.name);
            }
        }
        worst = worst.max(seq_worst);
    }
    println!("features -> world: largest joint error {worst:.2e} cm over all sequences");
}

#[test]
fn facing_puts_the_waist_line_along_x_and_keeps_bone_lengths() {
    let (mut worst_angle, mut worst_bone) = (0.0f64, 0.0f64);
    let (mut forward, mut frames) = (0usize, 0usize);
    for seq in all() {
        let features = MotionFeatures::new(seq, None);
        for (faced, original) in features.points.iter().zip(&seq.skeletons) {
            let (l, r) = (faced[WAIST_LEFT], faced[WAIST_RIGHT]);
            let (dx, dz) = (f64::from(r[0] - l[0]), f64::from(r[2] - l[2]));
            assert!(dx > 0.0, "{}: waist line points to -X", seq.name);
            worst_angle = worst_angle.max(dz.atan2(dx).abs());
            for (a, b) in BONES {
                let faced_len = dist(a.position(faced), b.position(faced));
                let len = dist(a.position(original), b.position(original));
                worst_bone = worst_bone.max((faced_len - len).abs());
            }
            let heel_to_toe: f32 = (0..3)
                .map(|k| {
                    (faced[TOE_LEFT][k] + faced[TOE_RIGHT][k]
                        - faced[HEEL_LEFT][k]
                        - faced[HEEL_RIGHT][k])
                        * FORWARD[k]
                })
                .sum();
            forward += usize::from(heel_to_toe > 0.0);
            frames += 1;
        }
    }
    let forward_share = forward as f64 / frames as f64;
    println!(
        "facing: largest waist-line angle from +X {worst_angle:.2e} rad, \
         largest bone length change {worst_bone:.2e} cm, \
         feet point along FORWARD in {:.2}% of {frames} frames",
        100.0 * forward_share
    );
    assert!(worst_angle < 1e-4, "{worst_angle} rad");
    assert!(worst_bone < 1e-3, "{worst_bone} cm");
    assert!(forward_share > 0.99, "{forward_share}");
}

#[test]
fn spur_threshold_follows_from_the_data() {
    let mut devs: Vec<f32> = Vec::new();
    let mut per_style = Vec::new();
    for style in Style::DATASET {
        let mut worst = 0.0f32;
        for seq in all().iter().filter(|s| s.style == style) {
            let d = spur::deviations(&MotionFeatures::new(seq, None).points);
            worst = d.iter().copied().fold(worst, f32::max);
            devs.extend(d);
        }
        per_style.push(format!("{style} {worst:.1}"));
    }
    devs.sort_by(f32::total_cmp);
    let p = percentile(&devs, THRESHOLD_PERCENTILE);
    println!(
        "spur window deviation over {} windows: median {:.1} cm, p99 {:.1}, p99.9 {:.1}, \
         p{THRESHOLD_PERCENTILE} {p:.1}, p99.99 {:.1}, largest per style: {}",
        devs.len(),
        percentile(&devs, 50.0),
        percentile(&devs, 99.0),
        percentile(&devs, 99.9),
        percentile(&devs, 99.99),
        per_style.join(", ")
    );
    assert_eq!(p.ceil(), THRESHOLD_CM, "p{THRESHOLD_PERCENTILE} = {p}");
}

#[test]
fn spur_removal_touches_under_one_percent_of_frames() {
    let (mut touched, mut frames) = (0, 0);
    for seq in all() {
        let features = MotionFeatures::new(seq, Some(THRESHOLD_CM));
        assert!(
            spur::deviations(&features.points)
                .iter()
                .all(|&d| d <= THRESHOLD_CM),
            "{}: a spur is left",
            seq.name
        );
        if !features.spur_frames.is_empty() {
            println!("  {}: {} frames", seq.name, features.spur_frames.len());
        }
        touched += features.spur_frames.len();
        frames += seq.frames();
    }
    let share = touched as f64 / frames as f64;
    println!(
        "spur removal touched {touched} of {frames} frames ({:.3}%)",
        100.0 * share
    );
    assert!(share < 0.01, "{share}");
}

#[test]
fn spur_removal_removes_an_injected_30_cm_spike() {
    // A 30 cm jump of one joint for one frame, tried at many places: every
    // 50th frame of every sequence, cycling through joints and directions.
    // The spike counts as cut when the joint ends within 10 cm of its clean
    // place; in tango's fastest passages the interpolation between the
    // frames around the spike can itself be further off than that.
    let (mut tried, mut cut, mut worst_left, mut worst_tango) = (0, 0, 0.0f64, 0.0f64);
    let directions = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for seq in all() {
        let clean = MotionFeatures::new(seq, Some(THRESHOLD_CM)).points;
        for (n, t) in (10..clean.len() - 10).step_by(50).enumerate() {
            let (j, dir) = (n % JOINTS, directions[n % 3]);
            let mut spiked = clean.clone();
            for k in 0..3 {
                spiked[t][j][k] += 30.0 * dir[k];
            }
            let touched = spur::remove_spurs(&mut spiked, THRESHOLD_CM);
            assert!(
                touched.contains(&t),
                "{} frame {t}: spike not found",
                seq.name
            );
            let left = dist(spiked[t][j], clean[t][j]);
            tried += 1;
            cut += usize::from(left < 10.0);
            if seq.style == Style::TANGO {
                worst_tango = worst_tango.max(left);
            } else {
                worst_left = worst_left.max(left);
            }
        }
    }
    println!(
        "injected 30 cm spikes: all {tried} found, {cut} cut to within 10 cm; \
         largest distance left from the clean joint {worst_left:.1} cm \
         ({worst_tango:.1} cm in tango)"
    );
    assert!(worst_left < 10.0, "{worst_left} cm");
    assert!(worst_tango < 20.0, "{worst_tango} cm");
    assert!(cut as f64 >= 0.99 * tried as f64, "{cut} of {tried}");
}

#[test]
fn the_split_is_stratified_and_fixed() {
    let names: Vec<String> = all().iter().map(|s| s.name.clone()).collect();
    assert_eq!(
        split::stratified(&names, VALIDATION_SHARE),
        VALIDATION.map(String::from).to_vec()
    );
    for style in Style::DATASET {
        let own: Vec<&Sequence> = all().iter().filter(|s| s.style == style).collect();
        let val = own
            .iter()
            .filter(|s| Part::of(&s.name) == Part::Validation)
            .count();
        assert_eq!(
            val,
            (own.len() as f64 * VALIDATION_SHARE).round() as usize,
            "{style}"
        );
        assert!(own.len() == 1 || val < own.len(), "{style}");
    }
    let tango = all().iter().find(|s| s.style == Style::TANGO).unwrap();
    assert_eq!(Part::of(&tango.name), Part::Train);
    let val_frames: usize = all()
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Validation)
        .map(|s| s.frames())
        .sum();
    let frames: usize = all().iter().map(|s| s.frames()).sum();
    println!(
        "validation: {} sequences ({}), {val_frames} of {frames} frames ({:.1}%)",
        VALIDATION.len(),
        VALIDATION.join(", "),
        100.0 * val_frames as f64 / frames as f64
    );
}

#[test]
fn validation_frames_are_measured_against_training() {
    // The split is by sequence, but sequences of one style may share
    // material; measure how much: every 50th validation frame against all
    // training frames of its style (pose features, rms distance per joint).
    let features: Vec<(&Sequence, Vec<target::Target>)> = all()
        .iter()
        .map(|s| (s, MotionFeatures::new(s, None).targets()))
        .collect();
    for style in Style::DATASET {
        let of = |part| {
            features
                .iter()
                .filter(move |(s, _)| s.style == style && Part::of(&s.name) == part)
        };
        let train: Vec<&target::Target> = of(Part::Train).flat_map(|(_, f)| f).collect();
        let (mut sampled, mut copies, mut close) = (0, 0, 0);
        for (seq, frames) in of(Part::Validation) {
            assert!(
                !train.is_empty(),
                "{}: no training sequence of its style",
                seq.name
            );
            for frame in frames.iter().step_by(50) {
                let nearest = train
                    .iter()
                    .map(|t| {
                        t[..target::POSE_DIMS]
                            .iter()
                            .zip(&frame[..target::POSE_DIMS])
                            .map(|(a, b)| (a - b).powi(2))
                            .sum::<f32>()
                    })
                    .fold(f32::INFINITY, f32::min);
                let rms = (nearest / JOINTS as f32).sqrt();
                sampled += 1;
                copies += usize::from(rms < 0.1);
                close += usize::from(rms < 1.0);
            }
        }
        if sampled > 0 {
            println!(
                "{style}: of {sampled} sampled validation frames, {:.0}% have a training frame \
                 within 0.1 cm rms per joint, {:.0}% within 1 cm",
                100.0 * copies as f64 / sampled as f64,
                100.0 * close as f64 / sampled as f64
            );
        }
    }
}

#[test]
fn training_statistics_normalise_and_round_trip() {
    let stats = stats::training_stats(all());
    assert_eq!(stats.dims(), DIMS);
    let back = Stats::from_json(&stats.to_json()).unwrap();
    assert_eq!(back, stats);

    // On the training data itself the normalised values have mean 0 and std 1.
    let mut rows: Vec<_> = all()
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Train)
        .flat_map(|s| MotionFeatures::new(s, Some(THRESHOLD_CM)).targets())
        .collect();
    let original = rows.clone();
    rows.iter_mut().for_each(|r| stats.normalise(r));
    let normalised = Stats::compute(&rows);
    for d in 0..DIMS {
        assert!(normalised.mean[d].abs() < 1e-3, "dim {d}");
        assert!((normalised.std[d] - 1.0).abs() < 1e-3, "dim {d}");
    }
    rows.iter_mut().for_each(|r| stats.denormalise(r));
    let worst = rows
        .iter()
        .zip(&original)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "{worst}");
    let names = target::dim_names();
    println!(
        "training statistics over {} frames; e.g. {} mean {:.1} std {:.1}, {} mean {:.2} std {:.2}",
        rows.len(),
        names[DIMS - 2],
        stats.mean[DIMS - 2],
        stats.std[DIMS - 2],
        names[DIMS - 4],
        stats.mean[DIMS - 4],
        stats.std[DIMS - 4]
    );
}

#[test]
fn root_motion_integrates_back_to_the_centre() {
    let seq = &all()[0];
    let yaw = facing::yaws(&seq.skeletons);
    let channels = root::channels(&seq.center, &yaw);
    let start = Start {
        x: f64::from(seq.center[0][0]),
        z: f64::from(seq.center[0][2]),
        yaw: yaw[0],
    };
    let path = root::integrate(&channels, start);
    let travelled: f64 = seq
        .center
        .windows(2)
        .map(|w| dist([w[0][0], 0.0, w[0][2]], [w[1][0], 0.0, w[1][2]]))
        .sum();
    for (t, (c, y)) in path.center.iter().zip(&path.yaw).enumerate() {
        for (a, b) in c.iter().zip(seq.center[t]) {
            assert!((a - f64::from(b)).abs() < 1e-3, "frame {t}");
        }
        assert!(root::wrap(y - yaw[t]).abs() < 1e-5, "frame {t}");
    }
    println!(
        "{}: centre travels {:.0} cm over {} frames, integrated back exactly",
        seq.name,
        travelled,
        seq.frames()
    );
}
