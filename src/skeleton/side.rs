//! Sides of the body and parts of the foot, with the bones and joints each
//! names.

use super::Bone;
use super::joint;

/// A side of the body, as the dancer sees it (the dancer's left is +X in
/// the rest pose).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The dancer's left.
    Left,
    /// The dancer's right.
    Right,
}

impl Side {
    /// Both sides, left first (the order of every per-side array).
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// Index of the side in per-side arrays: 0 left, 1 right.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The side's name in lower case (`left`, `right`).
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// The side's shoulder (clavicle) bone.
    pub fn shoulder(self) -> Bone {
        match self {
            Side::Left => Bone::LeftShoulder,
            Side::Right => Bone::RightShoulder,
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// The upper arm, forearm and hand bones of the side's arm, shoulder
    /// first.
    pub fn arm(self) -> [Bone; 3] {
        match self {
            Side::Left => [Bone::LeftArm, Bone::LeftForeArm, Bone::LeftHand],
            Side::Right => [Bone::RightArm, Bone::RightForeArm, Bone::RightHand],
        }
    }

    /// The shoulder, upper arm, forearm and hand bones of the side, from the
    /// spine out.
    pub fn shoulder_and_arm(self) -> [Bone; 4] {
        let [arm, fore, hand] = self.arm();
        let shoulder = match self {
            Side::Left => Bone::LeftShoulder,
            Side::Right => Bone::RightShoulder,
        };
        [shoulder, arm, fore, hand]
    }

    /// The thigh, shin, foot and toe bones of the side's leg, hip first.
    pub fn leg(self) -> [Bone; 4] {
        match self {
            Side::Left => [
                Bone::LeftUpLeg,
                Bone::LeftLeg,
                Bone::LeftFoot,
                Bone::LeftToeBase,
            ],
            Side::Right => [
                Bone::RightUpLeg,
                Bone::RightLeg,
                Bone::RightFoot,
                Bone::RightToeBase,
            ],
        }
    }

    /// The side's ankle, heel and toe points (indices into the 23 points).
    pub const fn ankle_heel_toe(self) -> [usize; 3] {
        match self {
            Side::Left => [joint::ANKLE_LEFT, joint::HEEL_LEFT, joint::TOE_LEFT],
            Side::Right => [joint::ANKLE_RIGHT, joint::HEEL_RIGHT, joint::TOE_RIGHT],
        }
    }

    /// The side's shoulder, elbow, wrist and hand points, and the marker
    /// that gives the hand's direction (the capture labels the two markers
    /// B for the left hand and A for the right).
    pub const fn arm_points(self) -> [usize; 5] {
        use joint::*;
        match self {
            Side::Left => [
                SHOULDER_LEFT,
                ELBOW_LEFT,
                WRIST_LEFT,
                HAND_LEFT,
                HAND_DIRECTION_B,
            ],
            Side::Right => [
                SHOULDER_RIGHT,
                ELBOW_RIGHT,
                WRIST_RIGHT,
                HAND_RIGHT,
                HAND_DIRECTION_A,
            ],
        }
    }

    /// The side's heel and toe joints (indices into the 21 joints).
    pub const fn heel_and_toe(self) -> [usize; 2] {
        match self {
            Side::Left => [joint::HEEL_LEFT, joint::TOE_LEFT],
            Side::Right => [joint::HEEL_RIGHT, joint::TOE_RIGHT],
        }
    }
}

/// A part of a foot that can stand on the floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FootPart {
    /// The heel; the ankle (the foot bone's head) holds still while it stands.
    Heel,
    /// The toe; the ball of the foot (the toe bone's head) holds still while
    /// it stands, and the foot pivots about it when the heel lifts.
    Toe,
}

impl FootPart {
    /// Both parts, heel first (the order of every per-part array).
    pub const BOTH: [FootPart; 2] = [FootPart::Heel, FootPart::Toe];

    /// Index of the part in per-part arrays: 0 heel, 1 toe.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The other part of the same foot.
    pub fn other(self) -> FootPart {
        match self {
            FootPart::Heel => FootPart::Toe,
            FootPart::Toe => FootPart::Heel,
        }
    }

    /// The part's name in lower case (`heel`, `toe`).
    pub fn name(self) -> &'static str {
        match self {
            FootPart::Heel => "heel",
            FootPart::Toe => "toe",
        }
    }

    /// The bone whose head holds still while this part of `side`'s foot
    /// stands: the foot bone for the heel, the toe bone for the toe.
    pub fn anchor(self, side: Side) -> Bone {
        let [_, _, foot, toe] = side.leg();
        match self {
            FootPart::Heel => foot,
            FootPart::Toe => toe,
        }
    }
}
