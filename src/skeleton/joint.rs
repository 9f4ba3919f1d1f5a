//! The 23 points of the dataset's skeletons: indices, names, the bones of
//! the stick figure drawn from them, and the frame types that carry them
//! between stages.
//!
//! Points 0 to 20 are the paper's 21 joints (Table 3), in that order; points 21
//! and 22 only give the direction of the hands.
//!
//! Where stages meet, a dancer's frame is [`Joints`] (the 21 body joints) or
//! [`Points`] (all 23 points): world positions in centimetres, +Y up, in the
//! dataset's axes (left-handed with its left and right labels; the
//! retargeting negates X to reach glTF's axes).

/// Number of points in every frame of `skeletons.json`.
pub const POINTS: usize = 23;
/// Number of joints the paper's motion features use (points 0 to 20).
pub const JOINTS: usize = 21;

/// One frame of the 21 body joints: world positions in centimetres, +Y up,
/// in the dataset's axes.
pub type Joints = [[f32; 3]; JOINTS];

/// One frame of all 23 points (the 21 joints and the two hand-direction
/// points), in the units and axes of [`Joints`].
pub type Points = [[f32; 3]; POINTS];

/// Head, left side.
pub const HEAD_LEFT: usize = 0;
/// Head, right side.
pub const HEAD_RIGHT: usize = 1;
/// Waist (middle of the back/sternum markers).
pub const WAIST: usize = 2;
/// Left shoulder.
pub const SHOULDER_LEFT: usize = 3;
/// Left elbow.
pub const ELBOW_LEFT: usize = 4;
/// Left wrist.
pub const WRIST_LEFT: usize = 5;
/// Left hand.
pub const HAND_LEFT: usize = 6;
/// Left side of the waist (hip); with [`WAIST_RIGHT`] it gives the facing.
pub const WAIST_LEFT: usize = 7;
/// Left knee.
pub const KNEE_LEFT: usize = 8;
/// Left ankle.
pub const ANKLE_LEFT: usize = 9;
/// Left heel.
pub const HEEL_LEFT: usize = 10;
/// Left toe.
pub const TOE_LEFT: usize = 11;
/// Right shoulder.
pub const SHOULDER_RIGHT: usize = 12;
/// Right elbow.
pub const ELBOW_RIGHT: usize = 13;
/// Right wrist.
pub const WRIST_RIGHT: usize = 14;
/// Right hand.
pub const HAND_RIGHT: usize = 15;
/// Right side of the waist (hip); with [`WAIST_LEFT`] it gives the facing.
pub const WAIST_RIGHT: usize = 16;
/// Right knee.
pub const KNEE_RIGHT: usize = 17;
/// Right ankle.
pub const ANKLE_RIGHT: usize = 18;
/// Right heel.
pub const HEEL_RIGHT: usize = 19;
/// Right toe.
pub const TOE_RIGHT: usize = 20;
/// First extra point giving the direction of the hands.
pub const HAND_DIRECTION_A: usize = 21;
/// Second extra point giving the direction of the hands.
pub const HAND_DIRECTION_B: usize = 22;

/// Each of the 21 joints' counterpart on the other side of the body (the
/// head's sides, the arms and the legs exchanged; the waist is its own).
pub const MIRROR: [usize; JOINTS] = mirror_table();

const fn mirror_table() -> [usize; JOINTS] {
    let mut out = [0; JOINTS];
    let mut j = 0;
    while j < JOINTS {
        out[j] = match j {
            HEAD_LEFT => HEAD_RIGHT,
            HEAD_RIGHT => HEAD_LEFT,
            WAIST => WAIST,
            // Shoulder to toe, left then right, in the same order.
            SHOULDER_LEFT..=TOE_LEFT => j + (SHOULDER_RIGHT - SHOULDER_LEFT),
            _ => j - (SHOULDER_RIGHT - SHOULDER_LEFT),
        };
        j += 1;
    }
    out
}

/// Names of the 23 points, indexed like the skeletons.
pub const NAMES: [&str; POINTS] = [
    "head-left",
    "head-right",
    "waist",
    "shoulder-left",
    "elbow-left",
    "wrist-left",
    "hand-left",
    "waist-left",
    "knee-left",
    "ankle-left",
    "heel-left",
    "toe-left",
    "shoulder-right",
    "elbow-right",
    "wrist-right",
    "hand-right",
    "waist-right",
    "knee-right",
    "ankle-right",
    "heel-right",
    "toe-right",
    "hand-direction-a",
    "hand-direction-b",
];

/// One end of a bone: a point, or the midpoint of two points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The point with this index.
    Point(usize),
    /// The midpoint of the two points with these indices.
    Mid(usize, usize),
}

impl End {
    /// Position of this end in one frame of points.
    pub fn position(self, points: &[[f32; 3]]) -> [f32; 3] {
        match self {
            End::Point(i) => points[i],
            End::Mid(a, b) => {
                let (p, q) = (points[a], points[b]);
                [
                    0.5 * (p[0] + q[0]),
                    0.5 * (p[1] + q[1]),
                    0.5 * (p[2] + q[2]),
                ]
            }
        }
    }
}

const NECK: End = End::Mid(SHOULDER_LEFT, SHOULDER_RIGHT);
const HEAD: End = End::Mid(HEAD_LEFT, HEAD_RIGHT);
const FOOT_LEFT: End = End::Mid(HEEL_LEFT, TOE_LEFT);
const FOOT_RIGHT: End = End::Mid(HEEL_RIGHT, TOE_RIGHT);

/// The bones of the dataset's stick figure (the drawing its authors made),
/// as pairs of ends. Midpoints stand for the neck (between the shoulders), the
/// head centre and the middle of each foot.
pub const BONES: [(End, End); 21] = [
    (End::Point(HEAD_LEFT), End::Point(HEAD_RIGHT)),
    (HEAD, NECK),
    (End::Point(SHOULDER_LEFT), NECK),
    (NECK, End::Point(SHOULDER_RIGHT)),
    (End::Point(SHOULDER_LEFT), End::Point(ELBOW_LEFT)),
    (End::Point(ELBOW_LEFT), End::Point(WRIST_LEFT)),
    (End::Point(WRIST_LEFT), End::Point(HAND_LEFT)),
    (End::Point(SHOULDER_RIGHT), End::Point(ELBOW_RIGHT)),
    (End::Point(ELBOW_RIGHT), End::Point(WRIST_RIGHT)),
    (End::Point(WRIST_RIGHT), End::Point(HAND_RIGHT)),
    (End::Point(WAIST), NECK),
    (End::Point(WAIST), End::Point(WAIST_LEFT)),
    (End::Point(WAIST_LEFT), End::Point(KNEE_LEFT)),
    (End::Point(KNEE_LEFT), End::Point(ANKLE_LEFT)),
    (End::Point(ANKLE_LEFT), FOOT_LEFT),
    (End::Point(HEEL_LEFT), End::Point(TOE_LEFT)),
    (End::Point(WAIST), End::Point(WAIST_RIGHT)),
    (End::Point(WAIST_RIGHT), End::Point(KNEE_RIGHT)),
    (End::Point(KNEE_RIGHT), End::Point(ANKLE_RIGHT)),
    (End::Point(ANKLE_RIGHT), FOOT_RIGHT),
    (End::Point(HEEL_RIGHT), End::Point(TOE_RIGHT)),
];
