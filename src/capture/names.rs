//! Bone names: which joint of a BVH plays which of our bones, by preset.
//!
//! One table per naming scheme:
//!
//! - dance2gltf: our own BVH writer's names (Mixamo's stems, no prefix);
//! - Mixamo: `mixamorig:Hips`, `mixamorig1:Hips`, `Character_Hips`,
//!   `mixamorigHips`: the name after any `:` or `|` namespace, less a
//!   `mixamorig<digits>` or `..._` prefix, is our name;
//! - CMU: the CMU motion-capture library's BVH names (Hips, LowerBack,
//!   Spine, Spine1, Neck, Neck1, Head, LeftShoulder, LeftArm, LeftForeArm,
//!   LeftHand, LeftFingerBase, LThumb, LHipJoint, LeftUpLeg, LeftLeg,
//!   LeftFoot, LeftToeBase, ...), known by its LowerBack or hip joints;
//! - Rigify: the deform bones (DEF-spine.001, DEF-upper_arm.L, ...), as the
//!   Blender add-on's table has them.

use crate::retarget::Bone;

use super::bvh::Bvh;

/// The bones a capture must have: the ones whose heads or tails give the 21
/// joints (the waist is the Spine's head, the head markers sit on the Head).
pub const NEEDED: [Bone; 16] = [
    Bone::Spine,
    Bone::Head,
    Bone::LeftArm,
    Bone::LeftForeArm,
    Bone::LeftHand,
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

/// A naming scheme of skeletons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// The CMU motion-capture library.
    Cmu,
    /// dance2gltf's own BVH writer.
    Dance2gltf,
    /// Mixamo, with any prefix.
    Mixamo,
    /// Rigify's deform bones.
    Rigify,
}

impl Preset {
    /// The presets in the order they are tried when several match.
    pub const ALL: [Preset; 4] = [
        Preset::Cmu,
        Preset::Dance2gltf,
        Preset::Mixamo,
        Preset::Rigify,
    ];

    /// The preset's name as reports show it.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Cmu => "CMU",
            Preset::Dance2gltf => "dance2gltf",
            Preset::Mixamo => "Mixamo",
            Preset::Rigify => "Rigify",
        }
    }

    /// Whether a joint's name is this preset's name for `bone`.
    fn matches(self, bone: Bone, name: &str) -> bool {
        match self {
            Preset::Dance2gltf => name == bone.name(),
            Preset::Mixamo => mixamo_stem(name) == bone.name(),
            Preset::Cmu => name.eq_ignore_ascii_case(bone.name()),
            Preset::Rigify => rigify(bone).is_some_and(|r| name.eq_ignore_ascii_case(&r)),
        }
    }

    /// Whether the skeleton is of this scheme at all, beyond its bones'
    /// names: CMU's has a LowerBack or LHipJoint (its other names are
    /// Mixamo's stems).
    fn fits(self, bvh: &Bvh) -> bool {
        match self {
            Preset::Cmu => bvh.joints.iter().any(|j| {
                ["LowerBack", "LHipJoint", "RHipJoint"]
                    .iter()
                    .any(|n| j.name.eq_ignore_ascii_case(n))
            }),
            _ => true,
        }
    }
}

/// A Mixamo name without its namespace and prefix: `mixamorig:Hips`,
/// `mixamorig1:Hips`, `Character_Hips` and `mixamorigHips` give `Hips`.
pub fn mixamo_stem(name: &str) -> &str {
    let stem = name.rsplit([':', '|']).next().unwrap_or(name);
    if let Some(rest) = stem.strip_prefix("mixamorig") {
        let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit());
        return rest.strip_prefix('_').unwrap_or(rest);
    }
    match stem.rfind('_') {
        Some(i) => &stem[i + 1..],
        None => stem,
    }
}

/// Rigify's deform bone for one of ours.
fn rigify(bone: Bone) -> Option<String> {
    use Bone::*;
    let side = |b: &str, s: &str| Some(format!("DEF-{b}.{s}"));
    match bone {
        Hips => Some("DEF-spine".into()),
        Spine => Some("DEF-spine.001".into()),
        Spine1 => Some("DEF-spine.002".into()),
        Spine2 => Some("DEF-spine.003".into()),
        Neck => Some("DEF-spine.004".into()),
        Head => Some("DEF-spine.006".into()),
        LeftShoulder => side("shoulder", "L"),
        LeftArm => side("upper_arm", "L"),
        LeftForeArm => side("forearm", "L"),
        LeftHand => side("hand", "L"),
        LeftUpLeg => side("thigh", "L"),
        LeftLeg => side("shin", "L"),
        LeftFoot => side("foot", "L"),
        LeftToeBase => side("toe", "L"),
        RightShoulder => side("shoulder", "R"),
        RightArm => side("upper_arm", "R"),
        RightForeArm => side("forearm", "R"),
        RightHand => side("hand", "R"),
        RightUpLeg => side("thigh", "R"),
        RightLeg => side("shin", "R"),
        RightFoot => side("foot", "R"),
        RightToeBase => side("toe", "R"),
    }
}

/// Which joint of a BVH is each of our bones.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    /// The scheme that named them.
    pub preset: Preset,
    /// Per bone ([`Bone::index`]), the BVH joint; `None` for the bones not
    /// [`NEEDED`].
    pub joints: [Option<usize>; crate::retarget::BONE_COUNT],
}

impl Mapping {
    /// The joint of a needed bone.
    pub fn joint(&self, bone: Bone) -> usize {
        // `map` only returns mappings with every needed bone.
        self.joints[bone.index()].unwrap_or(0)
    }
}

/// The mapping of the first preset that names every needed bone, or the
/// first needed bone that the best-matching preset lacks.
pub fn map(bvh: &Bvh) -> Result<Mapping, &'static str> {
    let mut best: Option<(usize, &'static str)> = None;
    for preset in Preset::ALL {
        if !preset.fits(bvh) {
            continue;
        }
        let mut joints = [None; crate::retarget::BONE_COUNT];
        for bone in NEEDED {
            joints[bone.index()] = bvh
                .joints
                .iter()
                .position(|j| preset.matches(bone, &j.name));
        }
        let found = NEEDED
            .iter()
            .filter(|b| joints[b.index()].is_some())
            .count();
        if found == NEEDED.len() {
            return Ok(Mapping { preset, joints });
        }
        let missing = NEEDED
            .iter()
            .find(|b| joints[b.index()].is_none())
            .map_or(NEEDED[0].name(), |b| b.name());
        if best.is_none_or(|(n, _)| found > n) {
            best = Some((found, missing));
        }
    }
    Err(best.map_or(NEEDED[0].name(), |(_, missing)| missing))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixamo_stems() {
        for n in [
            "mixamorig:Hips",
            "mixamorig1:Hips",
            "Character_Hips",
            "mixamorigHips",
            "Hips",
            "a|b:mixamorig_Hips",
        ] {
            assert_eq!(mixamo_stem(n), "Hips", "{n}");
        }
    }

    /// A skeleton of bare names (no offsets or channels).
    fn named(names: &[String]) -> Bvh {
        Bvh {
            joints: names
                .iter()
                .map(|n| crate::capture::bvh::Joint {
                    name: n.clone(),
                    parent: None,
                    offset: glam::DVec3::ZERO,
                    channels: Vec::new(),
                    first_channel: 0,
                    end_site: None,
                })
                .collect(),
            frame_time: 0.04,
            channels: 0,
            values: Vec::new(),
        }
    }

    fn sides(names: &[&str], left: &str, right: &str) -> Vec<String> {
        let mut out = Vec::new();
        for n in names {
            if n.contains('#') {
                out.push(n.replace('#', left));
                out.push(n.replace('#', right));
            } else {
                out.push(n.to_string());
            }
        }
        out
    }

    #[test]
    fn each_preset_is_recognised() {
        let cmu = sides(
            &[
                "Hips",
                "LowerBack",
                "Spine",
                "Spine1",
                "Neck",
                "Neck1",
                "Head",
                "#Shoulder",
                "#Arm",
                "#ForeArm",
                "#Hand",
                "#FingerBase",
                "#HandIndex1",
                "#UpLeg",
                "#Leg",
                "#Foot",
                "#ToeBase",
                "LHipJoint",
                "RHipJoint",
                "LThumb",
                "RThumb",
            ],
            "Left",
            "Right",
        );
        assert_eq!(map(&named(&cmu)).unwrap().preset, Preset::Cmu);
        let ours: Vec<String> = Bone::ALL.iter().map(|b| b.name().to_string()).collect();
        assert_eq!(map(&named(&ours)).unwrap().preset, Preset::Dance2gltf);
        let mixamo: Vec<String> = ours.iter().map(|n| format!("mixamorig1:{n}")).collect();
        let m = map(&named(&mixamo)).unwrap();
        assert_eq!(m.preset, Preset::Mixamo);
        assert_eq!(
            m.joint(Bone::LeftForeArm),
            ours.iter().position(|n| n == "LeftForeArm").unwrap()
        );
        let rigify = sides(
            &[
                "DEF-spine",
                "DEF-spine.001",
                "DEF-spine.002",
                "DEF-spine.003",
                "DEF-spine.004",
                "DEF-spine.005",
                "DEF-spine.006",
                "DEF-shoulder.#",
                "DEF-upper_arm.#",
                "DEF-forearm.#",
                "DEF-hand.#",
                "DEF-thigh.#",
                "DEF-shin.#",
                "DEF-foot.#",
                "DEF-toe.#",
            ],
            "L",
            "R",
        );
        assert_eq!(map(&named(&rigify)).unwrap().preset, Preset::Rigify);
        let mut broken = mixamo.clone();
        broken.retain(|n| !n.ends_with("RightLeg"));
        assert_eq!(map(&named(&broken)), Err("RightLeg"));
    }

    #[test]
    fn rigify_names() {
        let p = Preset::Rigify;
        assert!(p.matches(Bone::LeftForeArm, "DEF-forearm.L"));
        assert!(p.matches(Bone::Spine, "def-spine.001"));
        assert!(!p.matches(Bone::Spine, "DEF-spine"));
    }
}
