//! The model's target: per frame the paper's 63 motion features (joints 0 to
//! 20, centred and facing-normalised, x y z each) followed by the four
//! root-motion channels; and the way back from it to room coordinates.

use glam::{DMat3, DVec3};

use super::dataset::Sequence;
use super::facing::{self, Frame};
use super::root::{self, RootMotion, Start, Trajectory};
use super::spur;
use crate::skeleton::joint::{HAND_DIRECTION_A, HAND_DIRECTION_B, JOINTS, MIRROR, NAMES};

/// Number of pose features per frame (21 joints × 3).
pub const POSE_DIMS: usize = JOINTS * 3;
/// Number of values per target frame: pose features then root channels.
pub const DIMS: usize = POSE_DIMS + root::CHANNELS;

/// One frame of the model's target.
pub type Target = [f32; DIMS];

/// Names of the [`DIMS`] target values, like `head-left.x` or `yaw-rate`.
pub fn dim_names() -> Vec<String> {
    NAMES[..JOINTS]
        .iter()
        .flat_map(|j| ["x", "y", "z"].map(|a| format!("{j}.{a}")))
        .chain(root::NAMES.iter().map(|n| n.to_string()))
        .collect()
}

/// A sequence turned into what the model learns from.
#[derive(Clone, Debug)]
pub struct MotionFeatures {
    /// The facing (yaw, rad) of every frame, measured before spur removal.
    pub yaw: Vec<f64>,
    /// All 23 points per frame, relative to the centre and facing-normalised,
    /// with spurs removed when asked. Points 21 and 22 (hand direction) are
    /// turned like the rest, for the retargeter.
    pub points: Vec<Frame>,
    /// Root-motion channels per frame (from the centres and yaws as captured).
    pub root: Vec<RootMotion>,
    /// Where the dancer stands and faces at frame 0.
    pub start: Start,
    /// Frames that spur removal replaced (sorted).
    pub spur_frames: Vec<usize>,
}

impl MotionFeatures {
    /// Features of a sequence, with spur removal at `spur_threshold` cm
    /// ([`spur::THRESHOLD_CM`] for the dataset) or without it (`None`).
    pub fn new(seq: &Sequence, spur_threshold: Option<f32>) -> Self {
        let yaw = facing::yaws(&seq.skeletons);
        let mut points = facing::normalise(&seq.skeletons, &yaw);
        let spur_frames = match spur_threshold {
            Some(th) => spur::remove_spurs(&mut points, th),
            None => Vec::new(),
        };
        let root = root::channels(&seq.center, &yaw);
        let start = match (seq.center.first(), yaw.first()) {
            (Some(c), Some(&y)) => Start {
                x: f64::from(c[0]),
                z: f64::from(c[2]),
                yaw: y,
            },
            _ => Start::default(),
        };
        MotionFeatures {
            yaw,
            points,
            root,
            start,
            spur_frames,
        }
    }

    /// The target vector of every frame.
    pub fn targets(&self) -> Vec<Target> {
        self.points
            .iter()
            .zip(&self.root)
            .map(|(p, &r)| target(p, r))
            .collect()
    }

    /// The two hand-direction points (21, 22) of every frame, centred and
    /// facing-normalised like the joints.
    pub fn hand_directions(&self) -> Vec<[[f32; 3]; 2]> {
        self.points
            .iter()
            .map(|p| [p[HAND_DIRECTION_A], p[HAND_DIRECTION_B]])
            .collect()
    }
}

/// The target of one frame: the facing-normalised pose's joints 0 to 20
/// flattened as x, y, z, then the root channels.
pub fn target(pose: &Frame, root: RootMotion) -> Target {
    let mut out = [0.0; DIMS];
    for (j, p) in pose[..JOINTS].iter().enumerate() {
        out[3 * j..3 * j + 3].copy_from_slice(p);
    }
    out[POSE_DIMS..].copy_from_slice(&root.to_array());
    out
}

/// The facing-normalised joints 0 to 20 of a target frame.
pub fn pose(target: &Target) -> [[f32; 3]; JOINTS] {
    std::array::from_fn(|j| [target[3 * j], target[3 * j + 1], target[3 * j + 2]])
}

/// The root channels of a target frame.
pub fn root_motion(target: &Target) -> RootMotion {
    let mut a = [0.0; root::CHANNELS];
    a.copy_from_slice(&target[POSE_DIMS..]);
    RootMotion::from_array(a)
}

/// A target frame's mirror image: left and right exchanged (each joint
/// takes its counterpart's position with its sideways axis, X, negated),
/// the sideways steps and the turns reversed.
pub fn mirrored(target: &Target) -> Target {
    let mut out = *target;
    for (j, &other) in MIRROR.iter().enumerate() {
        out[3 * j] = -target[3 * other];
        out[3 * j + 1] = target[3 * other + 1];
        out[3 * j + 2] = target[3 * other + 2];
    }
    let mut root = root_motion(target);
    root.sideways = -root.sideways;
    root.yaw_rate = -root.yaw_rate;
    out[POSE_DIMS..].copy_from_slice(&root.to_array());
    out
}

/// Places facing-normalised, centred frames (of any number of points) in the
/// room along a trajectory: each frame turned by its yaw and moved to its
/// centre (cm).
pub fn place<const N: usize>(frames: &[[[f32; 3]; N]], path: &Trajectory) -> Vec<[[f32; 3]; N]> {
    frames
        .iter()
        .zip(path.center.iter().zip(&path.yaw))
        .map(|(frame, (c, &yaw))| {
            let m = DMat3::from_rotation_y(yaw);
            let c = DVec3::from(*c);
            frame.map(|p| (c + m * DVec3::from(p.map(f64::from))).as_vec3().to_array())
        })
        .collect()
}

/// The captured dance of a dataset sequence as the model learns it: the
/// room coordinates (cm) of joints 0 to 20 with the capture's spurs removed
/// ([`spur::THRESHOLD_CM`]).
pub fn captured_joints(seq: &Sequence) -> Vec<[[f32; 3]; JOINTS]> {
    let features = MotionFeatures::new(seq, Some(spur::THRESHOLD_CM));
    world_joints(&features.targets(), features.start)
}

/// The room coordinates (cm) of joints 0 to 20 for a sequence of target
/// frames, integrating the root channels from `start`.
pub fn world_joints(targets: &[Target], start: Start) -> Vec<[[f32; 3]; JOINTS]> {
    let roots: Vec<RootMotion> = targets.iter().map(root_motion).collect();
    let poses: Vec<_> = targets.iter().map(pose).collect();
    place(&poses, &root::integrate(&roots, start))
}
