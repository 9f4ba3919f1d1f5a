//! The bones of the dancer's armature: Mixamo's names and hierarchy, the
//! 22 bones every stage and every file of ours speaks of.

/// Number of bones of the armature.
pub const BONE_COUNT: usize = 22;

/// A bone of the armature; the discriminant is its index in [`Bone::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Bone {
    Hips,
    Spine,
    Spine1,
    Spine2,
    Neck,
    Head,
    LeftShoulder,
    LeftArm,
    LeftForeArm,
    LeftHand,
    RightShoulder,
    RightArm,
    RightForeArm,
    RightHand,
    LeftUpLeg,
    LeftLeg,
    LeftFoot,
    LeftToeBase,
    RightUpLeg,
    RightLeg,
    RightFoot,
    RightToeBase,
}

impl Bone {
    /// All bones, every parent before its children.
    pub const ALL: [Bone; BONE_COUNT] = [
        Bone::Hips,
        Bone::Spine,
        Bone::Spine1,
        Bone::Spine2,
        Bone::Neck,
        Bone::Head,
        Bone::LeftShoulder,
        Bone::LeftArm,
        Bone::LeftForeArm,
        Bone::LeftHand,
        Bone::RightShoulder,
        Bone::RightArm,
        Bone::RightForeArm,
        Bone::RightHand,
        Bone::LeftUpLeg,
        Bone::LeftLeg,
        Bone::LeftFoot,
        Bone::LeftToeBase,
        Bone::RightUpLeg,
        Bone::RightLeg,
        Bone::RightFoot,
        Bone::RightToeBase,
    ];

    /// Index of the bone in [`Bone::ALL`] and in every per-bone array.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The bone's name (Mixamo's, without the `mixamorig:` prefix).
    pub fn name(self) -> &'static str {
        match self {
            Bone::Hips => "Hips",
            Bone::Spine => "Spine",
            Bone::Spine1 => "Spine1",
            Bone::Spine2 => "Spine2",
            Bone::Neck => "Neck",
            Bone::Head => "Head",
            Bone::LeftShoulder => "LeftShoulder",
            Bone::LeftArm => "LeftArm",
            Bone::LeftForeArm => "LeftForeArm",
            Bone::LeftHand => "LeftHand",
            Bone::RightShoulder => "RightShoulder",
            Bone::RightArm => "RightArm",
            Bone::RightForeArm => "RightForeArm",
            Bone::RightHand => "RightHand",
            Bone::LeftUpLeg => "LeftUpLeg",
            Bone::LeftLeg => "LeftLeg",
            Bone::LeftFoot => "LeftFoot",
            Bone::LeftToeBase => "LeftToeBase",
            Bone::RightUpLeg => "RightUpLeg",
            Bone::RightLeg => "RightLeg",
            Bone::RightFoot => "RightFoot",
            Bone::RightToeBase => "RightToeBase",
        }
    }

    /// The parent bone; `None` for the root, [`Bone::Hips`].
    pub fn parent(self) -> Option<Bone> {
        use Bone::*;
        Some(match self {
            Hips => return None,
            Spine | LeftUpLeg | RightUpLeg => Hips,
            Spine1 => Spine,
            Spine2 => Spine1,
            Neck | LeftShoulder | RightShoulder => Spine2,
            Head => Neck,
            LeftArm => LeftShoulder,
            LeftForeArm => LeftArm,
            LeftHand => LeftForeArm,
            RightArm => RightShoulder,
            RightForeArm => RightArm,
            RightHand => RightForeArm,
            LeftLeg => LeftUpLeg,
            LeftFoot => LeftLeg,
            LeftToeBase => LeftFoot,
            RightLeg => RightUpLeg,
            RightFoot => RightLeg,
            RightToeBase => RightFoot,
        })
    }

    /// The bones whose parent is this one.
    pub fn children(self) -> impl Iterator<Item = Bone> {
        Bone::ALL
            .into_iter()
            .filter(move |b| b.parent() == Some(self))
    }

    /// True for bones without children (they end in an End Site in BVH).
    pub fn is_leaf(self) -> bool {
        self.children().next().is_none()
    }
}
