//! The humanoid armature: bones, T-pose rest pose fitted to a motion, and
//! forward kinematics.
//!
//! Every bone's rest frame has its local +Y along the bone, towards its child.
//! The rest pose is a T-pose facing +Z with +Y up: the dancer's left is +X.
//! Bone lengths are the medians of the motion's own joint distances, then the
//! whole armature is scaled so that it stands [`DANCER_HEIGHT`] tall.

use glam::{Mat3, Quat, Vec3};

use super::{Motion, RetargetError};
use crate::skeleton::joint::{self, JOINTS, POINTS};
use crate::skeleton::{BONE_COUNT, Bone, Pose, Side};
use crate::stats::upper_median;

/// Standing height of the armature in metres (the dancer's height in the paper).
pub const DANCER_HEIGHT: f32 = 1.62;

/// Where the ball of the foot (the toe bone's head) sits, as a fraction of
/// the median ankle-to-toe distance.
const BALL_FRACTION: f32 = 0.6;

/// The bone's orientation in the world in the T-pose, as the columns
/// (x, y, z) of its frame: y along the bone, x the axis the solver takes
/// from the body (the hip or shoulder line, a limb's bend axis).
pub fn rest_frame(bone: Bone) -> Mat3 {
    use Bone::*;
    match bone {
        Hips | Spine | Spine1 | Spine2 | Neck | Head => Mat3::IDENTITY,
        LeftShoulder | LeftArm | LeftForeArm | LeftHand => {
            Mat3::from_cols(Vec3::NEG_Y, Vec3::X, Vec3::Z)
        }
        RightShoulder | RightArm | RightForeArm | RightHand => {
            Mat3::from_cols(Vec3::Y, Vec3::NEG_X, Vec3::Z)
        }
        LeftUpLeg | LeftLeg | RightUpLeg | RightLeg => {
            Mat3::from_cols(Vec3::X, Vec3::NEG_Y, Vec3::NEG_Z)
        }
        LeftFoot | LeftToeBase | RightFoot | RightToeBase => {
            Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::NEG_Y)
        }
    }
}

/// A bone's world transform: the position of its head and its rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Position of the bone's head, metres.
    pub position: Vec3,
    /// Rotation of the bone's frame.
    pub rotation: Quat,
}

/// The skeleton the dances are retargeted to, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Armature {
    /// Head of each bone in its parent's frame; for the root, its rest
    /// position in the world.
    pub offsets: [Vec3; BONE_COUNT],
    /// Each bone's rest rotation relative to its parent (the root: the world).
    pub rest_local: [Quat; BONE_COUNT],
    /// Each bone's length along its local +Y: the distance to its children, or
    /// for a leaf, to its end.
    pub lengths: [f32; BONE_COUNT],
    /// Where each of the 21 body joints sits: a bone and a point in its frame.
    pub markers: [(Bone, Vec3); JOINTS],
    /// Per side (left, right), the Foot bone's rotation relative to the
    /// frame the solver measures from heel, ankle and toe (see
    /// [`foot_frame`]).
    pub foot_pitch: [Quat; 2],
    /// Per side (left, right), the Hand bone's turn about its own +Y relative
    /// to the frame the solver measures from the hand-direction point: the
    /// typical twist between that frame and the forearm's, taken out so that
    /// a relaxed hand lines up with its forearm.
    pub hand_turn: [Quat; 2],
    /// Metres of armature per centimetre of input motion.
    pub scale: f32,
}

/// Medians of a motion's proportions, in centimetres.
struct Proportions {
    hips: f32,
    hip_offset: Vec3,
    spine: f32,
    neck: f32,
    head_marker: Vec3,
    head_top: f32,
    clavicle: [f32; 2],
    upper_arm: [f32; 2],
    forearm: [f32; 2],
    hand: [f32; 2],
    thigh: [f32; 2],
    shin: [f32; 2],
    foot: [f32; 2],
    foot_pitch: [Quat; 2],
    hand_turn: [Quat; 2],
    toe: [f32; 2],
    heel: [Vec3; 2],
}

/// Points of one frame that are not joints themselves but anchor bones.
pub(crate) struct Landmarks {
    /// Midpoint of the hips: the root.
    pub hip_mid: Vec3,
    /// Midpoint of the shoulders: the base of the neck.
    pub neck_base: Vec3,
    /// Midpoint of the head markers.
    pub head_mid: Vec3,
}

impl Landmarks {
    /// The landmarks of one frame.
    pub fn of(p: &[Vec3; POINTS]) -> Landmarks {
        Landmarks {
            hip_mid: (p[joint::WAIST_LEFT] + p[joint::WAIST_RIGHT]) * 0.5,
            neck_base: (p[joint::SHOULDER_LEFT] + p[joint::SHOULDER_RIGHT]) * 0.5,
            head_mid: (p[joint::HEAD_LEFT] + p[joint::HEAD_RIGHT]) * 0.5,
        }
    }
}

/// Orthonormal frame with y along `y` and x from `x` made perpendicular to it,
/// as the columns (x, y, z); `None` when either is degenerate.
pub(crate) fn frame_from(y: Vec3, x: Vec3) -> Option<Mat3> {
    let y = y.try_normalize()?;
    let x = (x - y * x.dot(y)).try_normalize()?;
    Some(Mat3::from_cols(x, y, x.cross(y)))
}

/// The frame of a foot's rigid part as columns (x, y, z):
/// x normal to the heel-ankle-toe plane (the foot's lateral axis, which toe
/// bending leaves alone), y from the heel to the ankle.
pub fn foot_frame(p: &[Vec3; POINTS], side: Side) -> Option<Mat3> {
    let [ankle, heel, toe] = side.ankle_heel_toe();
    frame_from(
        p[ankle] - p[heel],
        (p[toe] - p[heel]).cross(p[toe] - p[ankle]),
    )
}

/// The upper median of the finite values ([`upper_median`]: the fit has
/// always measured so, and another convention would move every fitted rig);
/// `None` if there are none.
fn median(mut values: Vec<f32>) -> Option<f32> {
    values.retain(|v| v.is_finite());
    upper_median(&mut values)
}

/// Median over frames of a distance between two points.
fn median_distance(
    motion: &Motion,
    name: &'static str,
    f: impl Fn(&[Vec3; 23]) -> f32,
) -> Result<f32, RetargetError> {
    median(motion.frames.iter().map(f).filter(|d| *d > 1e-3).collect())
        .ok_or(RetargetError::Degenerate(name))
}

/// Component-wise median over frames of a point expressed in a frame.
fn median_local(
    motion: &Motion,
    name: &'static str,
    f: impl Fn(&[Vec3; 23]) -> Option<Vec3>,
) -> Result<Vec3, RetargetError> {
    let local: Vec<Vec3> = motion.frames.iter().filter_map(f).collect();
    let axis = |a: fn(&Vec3) -> f32| {
        median(local.iter().map(a).collect()).ok_or(RetargetError::Degenerate(name))
    };
    Ok(Vec3::new(axis(|v| v.x)?, axis(|v| v.y)?, axis(|v| v.z)?))
}

/// The typical twist of a hand against its forearm: the
/// circular mean, over frames where the elbow is clearly bent, of the angle
/// about the hand's axis from the forearm's bend axis (carried onto the hand
/// by the smallest swing) to the hand-direction point; as the turn that takes
/// it out. No turn when no frame qualifies.
fn hand_turn(motion: &Motion, side: Side) -> Quat {
    let [shoulder, elbow, wrist, hand, dir] = side.arm_points();
    let (mut sin, mut cos) = (0.0f64, 0.0f64);
    for p in &motion.frames {
        let (upper, fore) = (p[elbow] - p[shoulder], p[wrist] - p[elbow]);
        let normal = upper.cross(fore);
        let (Some(fore_y), Some(hand_y)) =
            (fore.try_normalize(), (p[hand] - p[wrist]).try_normalize())
        else {
            continue;
        };
        if !p[dir].is_finite() || normal.length() < 0.3 * upper.length() * fore.length() {
            continue;
        }
        let carried = Quat::from_rotation_arc(fore_y, hand_y) * normal.normalize();
        let (Some(from), Some(to)) = (
            carried.reject_from_normalized(hand_y).try_normalize(),
            (p[dir] - p[hand])
                .reject_from_normalized(hand_y)
                .try_normalize(),
        ) else {
            continue;
        };
        sin += f64::from(hand_y.dot(from.cross(to)));
        cos += f64::from(from.dot(to));
    }
    if sin == 0.0 && cos == 0.0 {
        return Quat::IDENTITY;
    }
    Quat::from_rotation_y(-(sin.atan2(cos) as f32))
}

impl Proportions {
    fn of(motion: &Motion) -> Result<Proportions, RetargetError> {
        use joint::*;
        let sides = |l: [usize; 2], r: [usize; 2], name| -> Result<[f32; 2], RetargetError> {
            Ok([
                median_distance(motion, name, |p| p[l[0]].distance(p[l[1]]))?,
                median_distance(motion, name, |p| p[r[0]].distance(p[r[1]]))?,
            ])
        };
        let foot = sides([ANKLE_LEFT, TOE_LEFT], [ANKLE_RIGHT, TOE_RIGHT], "Foot")?;
        // The Foot bone's rotation within the heel-ankle frame: +Y towards
        // the median direction of the toe.
        let pitch = |side: Side| -> Result<Quat, RetargetError> {
            let [ankle, _, toe] = side.ankle_heel_toe();
            let toe = median_local(motion, "Foot", |p| {
                let m = foot_frame(p, side)?;
                Some(m.transpose() * (p[toe] - p[ankle]))
            })?;
            let toe = toe
                .with_x(0.0)
                .try_normalize()
                .ok_or(RetargetError::Degenerate("Foot"))?;
            Ok(Quat::from_rotation_arc(Vec3::Y, toe))
        };
        let foot_pitch = [pitch(Side::Left)?, pitch(Side::Right)?];
        let toe = |side: Side| {
            let [ankle, _, toe] = side.ankle_heel_toe();
            median_distance(motion, "ToeBase", |p| match foot_frame(p, side) {
                Some(m) => {
                    let ball = p[ankle]
                        + Quat::from_mat3(&m)
                            * foot_pitch[side.index()]
                            * Vec3::Y
                            * foot[side.index()]
                            * BALL_FRACTION;
                    ball.distance(p[toe])
                }
                None => f32::NAN,
            })
        };
        let heel = |side: Side| {
            let [ankle, heel, _] = side.ankle_heel_toe();
            median_local(motion, "Foot", move |p| {
                let m = Mat3::from_quat(
                    Quat::from_mat3(&foot_frame(p, side)?) * foot_pitch[side.index()],
                );
                Some(m.transpose() * (p[heel] - p[ankle]))
            })
        };
        Ok(Proportions {
            hips: median_distance(motion, "Hips", |p| {
                Landmarks::of(p).hip_mid.distance(p[WAIST])
            })?,
            hip_offset: median_local(motion, "Hips", |p| {
                let l = Landmarks::of(p);
                let m = frame_from(p[WAIST] - l.hip_mid, p[WAIST_LEFT] - p[WAIST_RIGHT])?;
                Some(m.transpose() * (p[WAIST_LEFT] - l.hip_mid))
            })?,
            spine: median_distance(motion, "Spine", |p| {
                Landmarks::of(p).neck_base.distance(p[WAIST])
            })?,
            neck: median_distance(motion, "Neck", |p| {
                let l = Landmarks::of(p);
                l.neck_base.distance(l.head_mid)
            })?,
            head_marker: median_local(motion, "Head", |p| {
                let l = Landmarks::of(p);
                let m = frame_from(l.head_mid - l.neck_base, p[HEAD_LEFT] - p[HEAD_RIGHT])?;
                Some(m.transpose() * (p[HEAD_LEFT] - l.head_mid))
            })?,
            head_top: median_distance(motion, "Head", |p| p[HEAD_LEFT].distance(p[HEAD_RIGHT]))?,
            clavicle: [
                median_distance(motion, "LeftShoulder", |p| {
                    Landmarks::of(p).neck_base.distance(p[SHOULDER_LEFT])
                })?,
                median_distance(motion, "RightShoulder", |p| {
                    Landmarks::of(p).neck_base.distance(p[SHOULDER_RIGHT])
                })?,
            ],
            upper_arm: sides(
                [SHOULDER_LEFT, ELBOW_LEFT],
                [SHOULDER_RIGHT, ELBOW_RIGHT],
                "Arm",
            )?,
            forearm: sides(
                [ELBOW_LEFT, WRIST_LEFT],
                [ELBOW_RIGHT, WRIST_RIGHT],
                "ForeArm",
            )?,
            hand: sides([WRIST_LEFT, HAND_LEFT], [WRIST_RIGHT, HAND_RIGHT], "Hand")?,
            thigh: sides([WAIST_LEFT, KNEE_LEFT], [WAIST_RIGHT, KNEE_RIGHT], "UpLeg")?,
            shin: sides([KNEE_LEFT, ANKLE_LEFT], [KNEE_RIGHT, ANKLE_RIGHT], "Leg")?,
            toe: [toe(Side::Left)?, toe(Side::Right)?],
            heel: [heel(Side::Left)?, heel(Side::Right)?],
            foot,
            foot_pitch,
            hand_turn: Side::BOTH.map(|side| hand_turn(motion, side)),
        })
    }
}

impl Armature {
    /// Fits the armature to a motion (joint positions in centimetres): bone
    /// lengths are the motion's medians, then everything is scaled so that the
    /// T-pose stands `height` metres from its lowest foot point to the top of
    /// its head.
    pub fn fit(motion: &Motion, height: f32) -> Result<Armature, RetargetError> {
        if !(height.is_finite() && height > 0.0) {
            return Err(RetargetError::Height(height));
        }
        motion.validate()?;
        let p = Proportions::of(motion)?;
        use Bone::*;
        let mut lengths = [0.0f32; BONE_COUNT];
        let mut set = |b: Bone, v: f32| lengths[b.index()] = v;
        set(Hips, p.hips);
        for b in [Spine, Spine1, Spine2] {
            set(b, p.spine / 3.0);
        }
        set(Neck, p.neck);
        set(Head, p.head_top);
        for side in Side::BOTH {
            let ([sh, arm, fore, hand], [up, leg, foot, toe]) =
                (side.shoulder_and_arm(), side.leg());
            let side = side.index();
            set(sh, p.clavicle[side]);
            set(arm, p.upper_arm[side]);
            set(fore, p.forearm[side]);
            set(hand, p.hand[side]);
            set(up, p.thigh[side]);
            set(leg, p.shin[side]);
            set(foot, p.foot[side] * BALL_FRACTION);
            set(toe, p.toe[side]);
        }
        let mut offsets = [Vec3::ZERO; BONE_COUNT];
        let mut rest_local = [Quat::IDENTITY; BONE_COUNT];
        for b in Bone::ALL {
            let rest = Quat::from_mat3(&rest_frame(b));
            match b.parent() {
                None => rest_local[b.index()] = rest,
                Some(parent) => {
                    let parent_rest = Quat::from_mat3(&rest_frame(parent));
                    rest_local[b.index()] = (parent_rest.inverse() * rest).normalize();
                    offsets[b.index()] = Vec3::Y * lengths[parent.index()];
                }
            }
        }
        offsets[LeftUpLeg.index()] = p.hip_offset.with_z(0.0);
        offsets[RightUpLeg.index()] = -p.hip_offset.with_z(0.0);

        let heel = |h: Vec3| Vec3::new(0.0, h.y, h.z);
        let markers = [
            (Head, p.head_marker.with_z(0.0)),
            (Head, -p.head_marker.with_z(0.0)),
            (Spine, Vec3::ZERO),
            (LeftArm, Vec3::ZERO),
            (LeftForeArm, Vec3::ZERO),
            (LeftHand, Vec3::ZERO),
            (LeftHand, Vec3::Y * p.hand[0]),
            (LeftUpLeg, Vec3::ZERO),
            (LeftLeg, Vec3::ZERO),
            (LeftFoot, Vec3::ZERO),
            (LeftFoot, heel(p.heel[0])),
            (LeftToeBase, Vec3::Y * p.toe[0]),
            (RightArm, Vec3::ZERO),
            (RightForeArm, Vec3::ZERO),
            (RightHand, Vec3::ZERO),
            (RightHand, Vec3::Y * p.hand[1]),
            (RightUpLeg, Vec3::ZERO),
            (RightLeg, Vec3::ZERO),
            (RightFoot, Vec3::ZERO),
            (RightFoot, heel(p.heel[1])),
            (RightToeBase, Vec3::Y * p.toe[1]),
        ];
        let mut armature = Armature {
            offsets,
            rest_local,
            lengths,
            markers,
            foot_pitch: p.foot_pitch,
            hand_turn: p.hand_turn,
            scale: 1.0,
        };
        // Stand the T-pose on y = 0, then scale it to the wanted height.
        let rest = armature.rest_globals();
        let marks = armature.marker_positions(&rest);
        let floor = marks.iter().map(|m| m.y).fold(f32::INFINITY, f32::min);
        let head = &rest[Head.index()];
        let top = (head.position + head.rotation * Vec3::Y * lengths[Head.index()]).y;
        let tall = top - floor;
        if tall.is_nan() || tall <= 1.0 {
            return Err(RetargetError::Degenerate("Hips"));
        }
        let scale = height / tall;
        armature.offsets[Hips.index()] = Vec3::new(0.0, -floor, 0.0);
        for o in &mut armature.offsets {
            *o *= scale;
        }
        for l in &mut armature.lengths {
            *l *= scale;
        }
        for (_, m) in &mut armature.markers {
            *m *= scale;
        }
        armature.scale = scale;
        Ok(armature)
    }

    /// World transforms of all bones for a root position and local rotations.
    pub fn globals(&self, root: Vec3, local: &[Quat; BONE_COUNT]) -> [Transform; BONE_COUNT] {
        let mut out = [Transform {
            position: root,
            rotation: local[0],
        }; BONE_COUNT];
        for b in Bone::ALL {
            if let Some(parent) = b.parent() {
                let p = out[parent.index()];
                out[b.index()] = Transform {
                    position: p.position + p.rotation * self.offsets[b.index()],
                    rotation: p.rotation * local[b.index()],
                };
            }
        }
        out
    }

    /// World transforms of all bones in one pose of a clip.
    pub fn pose_globals(&self, pose: &Pose) -> [Transform; BONE_COUNT] {
        self.globals(pose.root, &pose.rotations)
    }

    /// World transforms of all bones in the rest pose.
    pub fn rest_globals(&self) -> [Transform; BONE_COUNT] {
        self.globals(self.offsets[0], &self.rest_local)
    }

    /// Positions of the 21 body joints given the bones' world transforms.
    pub fn marker_positions(&self, globals: &[Transform; BONE_COUNT]) -> [Vec3; JOINTS] {
        std::array::from_fn(|i| {
            let (bone, local) = self.markers[i];
            let g = globals[bone.index()];
            g.position + g.rotation * local
        })
    }

    /// The end of a bone (its head plus its length along local +Y) in the
    /// bone's own frame.
    pub fn tail(&self, bone: Bone) -> Vec3 {
        Vec3::Y * self.lengths[bone.index()]
    }
}
