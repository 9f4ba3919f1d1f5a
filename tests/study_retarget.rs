//! The retargeting on the dataset: on every dance the solved armature's joints
//! stay close to the captured ones, and no bone's quaternion flips sign
//! between frames. Prints the per-joint table that docs/export.md quotes.
//! With the feet locked, the joints off the legs keep their fit.

mod common;

use dance2gltf::motion;
use dance2gltf::retarget::{
    Armature, Motion, armature::DANCER_HEIGHT, plant_feet, solve, solver::joint_errors,
};
use dance2gltf::skeleton::JOINTS;
use dance2gltf::skeleton::joint::NAMES;

/// Share of frames in which a thigh or an upper arm (waist-to-knee,
/// shoulder-to-elbow) is more than 5 cm off its median length over the dance.
fn stray_share(motion: &Motion) -> f32 {
    use dance2gltf::skeleton::joint::*;
    let pairs = [
        (WAIST_LEFT, KNEE_LEFT),
        (WAIST_RIGHT, KNEE_RIGHT),
        (SHOULDER_LEFT, ELBOW_LEFT),
        (SHOULDER_RIGHT, ELBOW_RIGHT),
    ];
    let medians: Vec<f32> = pairs
        .iter()
        .map(|&(a, b)| {
            let mut v: Vec<f32> = motion.frames.iter().map(|f| f[a].distance(f[b])).collect();
            v.sort_by(f32::total_cmp);
            v[v.len() / 2]
        })
        .collect();
    let stray = motion
        .frames
        .iter()
        .filter(|f| {
            pairs
                .iter()
                .zip(&medians)
                .any(|(&(a, b), m)| (f[a].distance(f[b]) - m).abs() > 5.0)
        })
        .count();
    stray as f32 / motion.frames.len() as f32
}

#[test]
fn dataset_dances_are_reproduced_within_tolerance() {
    let dir = common::dataset_dir();
    let names = motion::sequence_names(&dir).unwrap();
    assert!(!names.is_empty(), "no sequences in {}", dir.display());
    let mut per_joint: Vec<Vec<f32>> = vec![Vec::new(); JOINTS];
    let mut frames = 0usize;
    // Per frame, the mean error over the 21 joints.
    let mut per_frame: Vec<f32> = Vec::new();
    // The error of the joints off the legs (all but the knees, ankles, heels
    // and toes, which the leg IK moves), summed, without and with the feet
    // locked.
    let on_legs = {
        use dance2gltf::skeleton::joint::*;
        [
            KNEE_LEFT,
            ANKLE_LEFT,
            HEEL_LEFT,
            TOE_LEFT,
            KNEE_RIGHT,
            ANKLE_RIGHT,
            HEEL_RIGHT,
            TOE_RIGHT,
        ]
    };
    let (mut off_legs, mut off_legs_locked, mut off_legs_count) = (0.0f64, 0.0f64, 0usize);
    println!(
        "{:<12} {:>7} {:>9} {:>8}",
        "sequence", "frames", "mean cm", "p95 cm"
    );
    for name in &names {
        let seq = motion::load_sequence(&dir, name).unwrap();
        let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
        let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
        let clip = solve(&armature, &input).unwrap();
        assert_eq!(clip.poses.len(), input.frames.len());
        for (i, pair) in clip.poses.windows(2).enumerate() {
            for (b, (q0, q1)) in pair[0].rotations.iter().zip(&pair[1].rotations).enumerate() {
                assert!(
                    q0.dot(*q1) >= 0.0,
                    "{name}: bone {b} flips sign at frame {}",
                    i + 1
                );
                assert!(
                    (q1.length() - 1.0).abs() < 1e-4,
                    "{name}: bone {b} not a unit quaternion"
                );
            }
        }
        let errors = joint_errors(&armature, &clip, &input);
        let (locked, _) = plant_feet(&armature, &clip);
        for (free, held) in errors.iter().zip(joint_errors(&armature, &locked, &input)) {
            for j in (0..JOINTS).filter(|j| !on_legs.contains(j)) {
                off_legs += f64::from(free[j]);
                off_legs_locked += f64::from(held[j]);
                off_legs_count += 1;
            }
        }
        let mut all: Vec<f32> = errors.iter().flatten().copied().collect();
        let (mean, p95, _) = common::stats(&mut all);
        println!(
            "{name:<12} {:>7} {mean:>9.2} {p95:>8.2} {:>8.1}",
            errors.len(),
            100.0 * stray_share(&input)
        );
        for e in &errors {
            per_frame.push(e.iter().sum::<f32>() / JOINTS as f32);
            for (j, v) in e.iter().enumerate() {
                per_joint[j].push(*v);
            }
        }
        frames += errors.len();
    }
    println!("\n| joint | mean (cm) | p95 (cm) | max (cm) |\n|---|---|---|---|");
    for (j, values) in per_joint.iter_mut().enumerate() {
        let (mean, p95, max) = common::stats(values);
        println!("| {j} {} | {mean:.2} | {p95:.2} | {max:.1} |", NAMES[j]);
    }
    let mut all: Vec<f32> = per_joint.into_iter().flatten().collect();
    let (mean, p95, max) = common::stats(&mut all);
    println!(
        "| all ({frames} frames, {} sequences) | {mean:.2} | {p95:.2} | {max:.1} |",
        names.len()
    );
    let (frame_mean, frame_p95, frame_max) = common::stats(&mut per_frame);
    println!(
        "\nper-frame mean over the 21 joints: mean {frame_mean:.2} cm, p95 {frame_p95:.2} cm, max {frame_max:.1} cm"
    );
    let (off, off_locked) = (
        off_legs / off_legs_count as f64,
        off_legs_locked / off_legs_count as f64,
    );
    println!(
        "joints off the legs: mean {off:.4} cm, with the feet locked {off_locked:.4} cm (+{:.4} cm)",
        off_locked - off
    );
    assert!(
        off_locked - off <= 0.1,
        "locking the feet raises the mean error off the legs by {:.3} cm",
        off_locked - off
    );
    assert!(mean < 2.0, "mean joint error {mean:.2} cm >= 2.0 cm");
    assert!(
        frame_p95 < 5.0,
        "95th percentile of the per-frame joint error {frame_p95:.2} cm >= 5 cm"
    );
    assert!(
        p95 < 5.0,
        "95th percentile over all joints and frames {p95:.2} cm >= 5 cm"
    );
}
