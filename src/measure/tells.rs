//! What a viewer tells a dance by: per clip of the exported armature's bone
//! heads, each bone's speed, acceleration and jerk, its place against the
//! hips (how far it strays, how fast it moves there), each foot part's
//! planted share and sliding, and the travel. The features of the
//! real-or-generated test (`crate::evaluation::real_or_generated`), and the
//! named tells it reports.
//!
//! Bone heads are in metres, +Y up, one array of [`BONE_COUNT`] a frame
//! (as [`crate::retarget::Armature::pose_globals`] places them). "Against
//! the hips" is in the hips' heading frame: from the hips' head, turned so
//! that the body's forward (the thighs' side crossed with up) is +Z. A
//! foot part is planted within [`PLANTED_CM`] of where it stands: the
//! [`FLOOR_QUANTILE`] quantile of its head's height over the clip.

use glam::{Quat, Vec3};

use super::feet::{FLOOR_QUANTILE, PLANTED_CM};
use crate::skeleton::{BONE_COUNT, Bone, FootPart, Side};
use crate::stats::{mean_and_spread, quantile};

/// One frame's bone heads (m).
pub type Heads = [Vec3; BONE_COUNT];

/// The bones other than the hips, which "against the hips" is of.
fn limbs() -> impl Iterator<Item = Bone> {
    Bone::ALL.into_iter().filter(|&b| b != Bone::Hips)
}

/// The foot parts, each with the bone whose head stands for it (the ankle
/// for the heel, the ball of the foot for the toe).
fn foot_parts() -> [(Side, FootPart); 4] {
    [
        (Side::Left, FootPart::Heel),
        (Side::Left, FootPart::Toe),
        (Side::Right, FootPart::Heel),
        (Side::Right, FootPart::Toe),
    ]
}

/// Features a clip has: four a bone, four a limb against the hips, two a
/// foot part, three of the hips' travel.
pub const FEATURES: usize = 4 * BONE_COUNT + 4 * (BONE_COUNT - 1) + 2 * 4 + 3;

/// The name of each feature [`Frames::clip_features`] gives, in its order.
pub fn feature_names() -> Vec<String> {
    let mut names = Vec::new();
    for b in Bone::ALL {
        let b = b.name();
        names.push(format!("{b}: speed, mean (m/s)"));
        names.push(format!("{b}: speed, spread (m/s)"));
        names.push(format!("{b}: acceleration, mean (m/s^2)"));
        names.push(format!("{b}: jerk, p95 (m/s^3)"));
    }
    for b in limbs() {
        let b = b.name();
        names.push(format!("{b}: sideways spread against the hips (m)"));
        names.push(format!("{b}: up-and-down spread against the hips (m)"));
        names.push(format!("{b}: forward spread against the hips (m)"));
        names.push(format!("{b}: speed against the hips (m/s)"));
    }
    for (side, part) in foot_parts() {
        let p = format!("{side:?} {}", part.name());
        names.push(format!("{p}: planted, share of frames"));
        names.push(format!("{p}: sliding while planted (m/s)"));
    }
    names.push("hips: travel speed (m/s)".into());
    names.push("hips: height spread (m)".into());
    names.push("hips: turning speed (deg/s)".into());
    names
}

/// A whole dance's per-frame quantities, which clips of it are summed from.
pub struct Frames {
    fps: f64,
    heads: Vec<Heads>,
    /// Each limb's head against the hips, per frame.
    against: Vec<[Vec3; BONE_COUNT]>,
    /// The hips' heading (radians about +Y), per frame.
    heading: Vec<f32>,
}

impl Frames {
    /// A dance's bone heads at `fps` frames a second.
    pub fn new(heads: Vec<Heads>, fps: f32) -> Frames {
        let heading: Vec<f32> = heads.iter().map(heading_of).collect();
        let against = heads
            .iter()
            .zip(&heading)
            .map(|(h, &yaw)| {
                let turn = Quat::from_rotation_y(-yaw);
                let hips = h[Bone::Hips.index()];
                h.map(|p| turn * (p - hips))
            })
            .collect();
        Frames {
            fps: f64::from(fps),
            heads,
            against,
            heading,
        }
    }

    /// Frames of the dance.
    pub fn len(&self) -> usize {
        self.heads.len()
    }

    /// Whether the dance has no frames.
    pub fn is_empty(&self) -> bool {
        self.heads.is_empty()
    }

    /// The features of frames `range` ([`feature_names`]' order); at least
    /// four frames.
    pub fn clip_features(&self, range: std::ops::Range<usize>) -> Vec<f64> {
        let (first, last) = (range.start, range.end.min(self.len()));
        let fps = self.fps;
        let at = |f: usize, b: usize| self.heads[f][b];
        let mut out = Vec::with_capacity(FEATURES);
        for b in 0..BONE_COUNT {
            let speed: Vec<f64> = (first + 1..last)
                .map(|f| f64::from(at(f, b).distance(at(f - 1, b))) * fps)
                .collect();
            let accel: Vec<f64> = (first + 2..last)
                .map(|f| {
                    f64::from((at(f, b) - 2.0 * at(f - 1, b) + at(f - 2, b)).length()) * fps * fps
                })
                .collect();
            let mut jerk: Vec<f64> = (first + 3..last)
                .map(|f| {
                    let d = at(f, b) - 3.0 * at(f - 1, b) + 3.0 * at(f - 2, b) - at(f - 3, b);
                    f64::from(d.length()) * fps * fps * fps
                })
                .collect();
            let (mean, spread) = mean_and_spread(&speed);
            out.push(mean);
            out.push(spread);
            out.push(mean_and_spread(&accel).0);
            out.push(quantile(&mut jerk, 0.95).unwrap_or(0.0));
        }
        for b in limbs() {
            let b = b.index();
            for axis in [0, 1, 2] {
                let along: Vec<f64> = (first..last)
                    .map(|f| f64::from(self.against[f][b][axis]))
                    .collect();
                out.push(mean_and_spread(&along).1);
            }
            let speed: Vec<f64> = (first + 1..last)
                .map(|f| f64::from(self.against[f][b].distance(self.against[f - 1][b])) * fps)
                .collect();
            out.push(mean_and_spread(&speed).0);
        }
        let planted_m = (PLANTED_CM / 100.0) as f32;
        // Where each foot part stands in this clip, heel then toe (a
        // capture's floor may drift over a song).
        let standing = FootPart::BOTH.map(|part| {
            let mut heights: Vec<f64> = (first..last)
                .flat_map(|f| Side::BOTH.map(|s| f64::from(at(f, part.anchor(s).index()).y)))
                .collect();
            quantile(&mut heights, FLOOR_QUANTILE).unwrap_or(0.0) as f32
        });
        for (side, part) in foot_parts() {
            let b = part.anchor(side).index();
            let planted: Vec<usize> = (first..last)
                .filter(|&f| at(f, b).y - standing[part.index()] <= planted_m)
                .collect();
            out.push(planted.len() as f64 / (last - first).max(1) as f64);
            let slides: Vec<f64> = planted
                .iter()
                .filter(|&&f| f > first)
                .map(|&f| {
                    let d = at(f, b) - at(f - 1, b);
                    f64::from(d.x.hypot(d.z)) * fps
                })
                .collect();
            out.push(mean_and_spread(&slides).0);
        }
        let hips = Bone::Hips.index();
        let travel: Vec<f64> = (first + 1..last)
            .map(|f| {
                let d = at(f, hips) - at(f - 1, hips);
                f64::from(d.x.hypot(d.z)) * fps
            })
            .collect();
        out.push(mean_and_spread(&travel).0);
        let height: Vec<f64> = (first..last).map(|f| f64::from(at(f, hips).y)).collect();
        out.push(mean_and_spread(&height).1);
        let turning: Vec<f64> = (first + 1..last)
            .map(|f| {
                let d = self.heading[f] - self.heading[f - 1];
                let d = (d + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                    - std::f32::consts::PI;
                f64::from(d.abs().to_degrees()) * fps
            })
            .collect();
        out.push(mean_and_spread(&turning).0);
        out
    }

    /// The features of each clip of `len` frames, `hop` frames apart (none
    /// where the dance is shorter than one clip).
    pub fn clips(&self, len: usize, hop: usize) -> Vec<Vec<f64>> {
        let len = len.max(4);
        (0..)
            .map(|k| k * hop.max(1))
            .take_while(|&start| start + len <= self.len())
            .map(|start| self.clip_features(start..start + len))
            .collect()
    }
}

/// The body's heading at a frame: the angle about +Y of its forward, the
/// thighs' side (left hip minus right hip) crossed with up; +Z is 0.
fn heading_of(h: &Heads) -> f32 {
    let side = h[Bone::LeftUpLeg.index()] - h[Bone::RightUpLeg.index()];
    let forward = side.cross(Vec3::Y);
    forward.x.atan2(forward.z)
}

/// A named tell: a mean over features of several bones, which the report
/// sets real against generated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tell {
    /// What it is called.
    pub name: &'static str,
    /// How near real it must come, as a share of real (0.2: within 20 %).
    pub within: f64,
    /// The features it averages: those whose name starts with one of the
    /// bones' names and ends with the measure.
    bones: &'static [&'static str],
    measure: &'static str,
}

impl Tell {
    /// The tells the evaluation reports, each with how near real it must
    /// come.
    pub const ALL: [Tell; 7] = [
        Tell {
            name: "heels planted, share of frames",
            within: 0.2,
            bones: &["Left heel", "Right heel"],
            measure: "planted, share of frames",
        },
        Tell {
            name: "toes planted, share of frames",
            within: 0.2,
            bones: &["Left toe", "Right toe"],
            measure: "planted, share of frames",
        },
        Tell {
            name: "thighs' spread against the hips, at the knees (m)",
            within: 0.2,
            bones: &["LeftLeg", "RightLeg"],
            measure: "spread against the hips (m)",
        },
        Tell {
            name: "shins' spread against the hips, at the ankles (m)",
            within: 0.2,
            bones: &["LeftFoot", "RightFoot"],
            measure: "spread against the hips (m)",
        },
        Tell {
            name: "legs' speed against the hips (m/s)",
            within: 0.2,
            bones: &[
                "LeftLeg",
                "LeftFoot",
                "LeftToeBase",
                "RightLeg",
                "RightFoot",
                "RightToeBase",
            ],
            measure: "speed against the hips (m/s)",
        },
        Tell {
            name: "torso's mean acceleration (m/s^2)",
            within: 0.05,
            bones: &["Spine", "Spine1", "Spine2"],
            measure: "acceleration, mean (m/s^2)",
        },
        Tell {
            name: "head's and neck's mean acceleration (m/s^2)",
            within: 0.05,
            bones: &["Neck", "Head"],
            measure: "acceleration, mean (m/s^2)",
        },
    ];

    /// The indices of the features it averages in [`feature_names`].
    pub fn features(&self) -> Vec<usize> {
        feature_names()
            .iter()
            .enumerate()
            .filter(|(_, n)| {
                self.bones
                    .iter()
                    .any(|b| n.starts_with(&format!("{b}:")) || n.starts_with(&format!("{b} ")))
                    && n.ends_with(self.measure)
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// Its value over clips: the mean of its features over them.
    pub fn of(&self, clips: &[Vec<f64>]) -> f64 {
        let features = self.features();
        let n = (features.len() * clips.len()).max(1) as f64;
        clips
            .iter()
            .map(|c| features.iter().map(|&k| c[k]).sum::<f64>())
            .sum::<f64>()
            / n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing body facing `yaw`, at `at`, its left foot lifted `lift`.
    fn body(at: Vec3, yaw: f32, lift: f32) -> Heads {
        let turn = Quat::from_rotation_y(yaw);
        let mut h = [Vec3::ZERO; BONE_COUNT];
        let place = |x: f32, y: f32, z: f32| at + turn * Vec3::new(x, y, z);
        for b in Bone::ALL {
            let side = match b.name().starts_with("Left") {
                true => 1.0,
                false => -1.0,
            };
            let name = b
                .name()
                .trim_start_matches("Left")
                .trim_start_matches("Right");
            let lift = if b.name().starts_with("Left") {
                lift
            } else {
                0.0
            };
            h[b.index()] = match name {
                "Hips" => place(0.0, 0.95, 0.0),
                "Spine" => place(0.0, 1.05, 0.0),
                "Spine1" => place(0.0, 1.2, 0.0),
                "Spine2" => place(0.0, 1.35, 0.0),
                "Neck" => place(0.0, 1.5, 0.0),
                "Head" => place(0.0, 1.6, 0.0),
                "Shoulder" => place(0.05 * side, 1.45, 0.0),
                "Arm" => place(0.18 * side, 1.45, 0.0),
                "ForeArm" => place(0.45 * side, 1.45, 0.0),
                "Hand" => place(0.7 * side, 1.45, 0.0),
                "UpLeg" => place(0.1 * side, 0.9, 0.0),
                "Leg" => place(0.1 * side, 0.5 + lift, 0.0),
                "Foot" => place(0.1 * side, 0.08 + lift, 0.0),
                _ => place(0.1 * side, 0.02 + lift, 0.12),
            };
        }
        h
    }

    #[test]
    fn a_feature_a_name() {
        let frames = Frames::new(vec![body(Vec3::ZERO, 0.0, 0.0); 10], 25.0);
        assert_eq!(frames.clip_features(0..10).len(), FEATURES);
        assert_eq!(feature_names().len(), FEATURES);
        for tell in Tell::ALL {
            assert!(!tell.features().is_empty(), "{}", tell.name);
        }
        assert_eq!(Tell::ALL[0].features().len(), 2);
        assert_eq!(Tell::ALL[2].features().len(), 6);
    }

    #[test]
    fn a_still_body_stands_and_a_walking_one_travels() {
        let names = feature_names();
        let k = |n: &str| names.iter().position(|x| x == n).unwrap();
        let still = Frames::new(vec![body(Vec3::ZERO, 0.0, 0.0); 50], 25.0).clip_features(0..50);
        assert_eq!(still[k("Left heel: planted, share of frames")], 1.0);
        assert_eq!(still[k("hips: travel speed (m/s)")], 0.0);
        assert!(still[k("Head: jerk, p95 (m/s^3)")] < 0.01);
        // Gliding 1 m/s (4 cm a frame) while turning 25 deg/s, the left
        // foot lifted 20 cm every other frame: it travels, turns, slides,
        // and its left leg moves against the hips.
        let heads: Vec<Heads> = (0..50)
            .map(|f| {
                let lift = if f % 2 == 0 { 0.0 } else { 0.2 };
                body(Vec3::Z * 0.04 * f as f32, (f as f32).to_radians(), lift)
            })
            .collect();
        let moving = Frames::new(heads, 25.0).clip_features(0..50);
        let travel = moving[k("hips: travel speed (m/s)")];
        assert!((travel - 1.0).abs() < 1e-4, "{travel}");
        let turning = moving[k("hips: turning speed (deg/s)")];
        assert!((turning - 25.0).abs() < 1e-3, "{turning}");
        let planted = moving[k("Left heel: planted, share of frames")];
        assert!((planted - 0.5).abs() < 0.03, "{planted}");
        assert_eq!(moving[k("Right heel: planted, share of frames")], 1.0);
        assert!(moving[k("Right heel: sliding while planted (m/s)")] > 0.9);
        let up = moving[k("LeftLeg: up-and-down spread against the hips (m)")];
        assert!((up - 0.1).abs() < 1e-3, "{up}");
        assert!(moving[k("RightLeg: up-and-down spread against the hips (m)")] < 1e-5);
        assert!(moving[k("LeftFoot: speed against the hips (m/s)")] > 4.0);
    }

    #[test]
    fn clips_are_whole_and_hop() {
        let frames = Frames::new(vec![body(Vec3::ZERO, 0.0, 0.0); 260], 25.0);
        assert_eq!(frames.clips(250, 125).len(), 1);
        assert_eq!(frames.clips(100, 50).len(), 4);
        assert!(
            Frames::new(vec![body(Vec3::ZERO, 0.0, 0.0); 10], 25.0)
                .clips(250, 125)
                .is_empty()
        );
    }
}
