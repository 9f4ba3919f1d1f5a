//! Rig bone-name presets: which bone of someone else's skeleton plays which
//! of ours, by the naming scheme it follows.
//!
//! One rule per scheme:
//!
//! - dance2gltf: our own names (Mixamo's stems, no prefix), as our glTF and
//!   BVH writers give them;
//! - Mixamo: `mixamorig:Hips`, `mixamorig1:Hips`, `Character_Hips`,
//!   `mixamorigHips`: the name after any `:` or `|` namespace, less a
//!   `mixamorig<digits>` or `..._` prefix, is our name;
//! - CMU: the CMU motion-capture library's BVH names (Hips, LowerBack,
//!   Spine, Spine1, Neck, Neck1, Head, LeftShoulder, LeftArm, LeftForeArm,
//!   LeftHand, LeftFingerBase, LThumb, LHipJoint, LeftUpLeg, LeftLeg,
//!   LeftFoot, LeftToeBase, ...): our names in any case, the skeleton known
//!   by its LowerBack or hip joints;
//! - Rigify: the deform bones (`DEF-spine.001`, `DEF-upper_arm.L`, ...);
//! - VRM: nodes named as the VRM humanoid bones (`hips`, `chest`,
//!   `leftUpperArm`, ...).
//!
//! The capture import and the Blender add-on both map through these.

use super::{BONE_COUNT, Bone};

/// A naming scheme of skeletons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// The CMU motion-capture library.
    Cmu,
    /// dance2gltf's own names.
    Dance2gltf,
    /// Mixamo, with any prefix.
    Mixamo,
    /// Rigify's deform bones.
    Rigify,
    /// The VRM humanoid bone names.
    Vrm,
}

impl Preset {
    /// The presets in the order they are tried when several match.
    pub const ALL: [Preset; 5] = [
        Preset::Cmu,
        Preset::Dance2gltf,
        Preset::Mixamo,
        Preset::Rigify,
        Preset::Vrm,
    ];

    /// The preset's name as reports show it.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Cmu => "CMU",
            Preset::Dance2gltf => "dance2gltf",
            Preset::Mixamo => "Mixamo",
            Preset::Rigify => "Rigify",
            Preset::Vrm => "VRM",
        }
    }

    /// What the preset names, in a line (for menus).
    pub fn description(self) -> &'static str {
        match self {
            Preset::Cmu => "The CMU motion-capture library's skeleton (LowerBack, LHipJoint)",
            Preset::Dance2gltf => "dance2gltf's own armature (Hips, LeftArm)",
            Preset::Mixamo => "Mixamo names with any prefix (mixamorig:Hips)",
            Preset::Rigify => "A generated Rigify rig's deform bones (DEF-spine)",
            Preset::Vrm => "VRM humanoid bone names (hips, leftUpperArm)",
        }
    }

    /// The preset with this name, in any case.
    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name))
    }

    /// Whether a bone's name is this preset's name for `bone`.
    pub fn matches(self, bone: Bone, name: &str) -> bool {
        match self {
            Preset::Dance2gltf => name == bone.name(),
            Preset::Mixamo => mixamo_stem(name) == bone.name(),
            Preset::Cmu => name.eq_ignore_ascii_case(bone.name()),
            Preset::Rigify => name.eq_ignore_ascii_case(&rigify(bone)),
            Preset::Vrm => name.eq_ignore_ascii_case(vrm(bone)),
        }
    }

    /// Whether a skeleton with these bone names is of this scheme at all,
    /// beyond its bones' names: CMU's has a LowerBack or LHipJoint (its other
    /// names are Mixamo's stems).
    pub fn fits<'a>(self, mut names: impl Iterator<Item = &'a str>) -> bool {
        match self {
            Preset::Cmu => names.any(|n| {
                ["LowerBack", "LHipJoint", "RHipJoint"]
                    .iter()
                    .any(|c| n.eq_ignore_ascii_case(c))
            }),
            _ => true,
        }
    }

    /// Per bone of ours ([`Bone::index`]), the first of `names` that this
    /// preset gives it, as an index into `names`.
    pub fn map(self, names: &[&str]) -> [Option<usize>; BONE_COUNT] {
        Bone::ALL.map(|bone| names.iter().position(|n| self.matches(bone, n)))
    }
}

/// The preset that maps the most of our bones onto a skeleton with these
/// names (the first of [`Preset::ALL`] on a tie, skipping presets that do not
/// [`Preset::fits`] it), with its mapping.
pub fn best_preset(names: &[&str]) -> (Preset, [Option<usize>; BONE_COUNT]) {
    let mut best = (Preset::Dance2gltf, [None; BONE_COUNT]);
    let mut most = 0;
    for preset in Preset::ALL {
        if !preset.fits(names.iter().copied()) {
            continue;
        }
        let map = preset.map(names);
        let found = map.iter().flatten().count();
        if found > most {
            (best, most) = ((preset, map), found);
        }
    }
    best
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
fn rigify(bone: Bone) -> String {
    use Bone::*;
    let side = |b: &str, s: &str| format!("DEF-{b}.{s}");
    match bone {
        Hips => "DEF-spine".into(),
        Spine => "DEF-spine.001".into(),
        Spine1 => "DEF-spine.002".into(),
        Spine2 => "DEF-spine.003".into(),
        Neck => "DEF-spine.004".into(),
        Head => "DEF-spine.006".into(),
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

/// The VRM humanoid bone that plays one of ours (VRM 0.x and 1.0 share the
/// names).
pub fn vrm(bone: Bone) -> &'static str {
    use Bone::*;
    match bone {
        Hips => "hips",
        Spine => "spine",
        Spine1 => "chest",
        Spine2 => "upperChest",
        Neck => "neck",
        Head => "head",
        LeftShoulder => "leftShoulder",
        LeftArm => "leftUpperArm",
        LeftForeArm => "leftLowerArm",
        LeftHand => "leftHand",
        LeftUpLeg => "leftUpperLeg",
        LeftLeg => "leftLowerLeg",
        LeftFoot => "leftFoot",
        LeftToeBase => "leftToes",
        RightShoulder => "rightShoulder",
        RightArm => "rightUpperArm",
        RightForeArm => "rightLowerArm",
        RightHand => "rightHand",
        RightUpLeg => "rightUpperLeg",
        RightLeg => "rightLowerLeg",
        RightFoot => "rightFoot",
        RightToeBase => "rightToes",
    }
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

    #[test]
    fn rigify_and_vrm_names() {
        assert!(Preset::Rigify.matches(Bone::LeftForeArm, "DEF-forearm.L"));
        assert!(Preset::Rigify.matches(Bone::Spine, "def-spine.001"));
        assert!(!Preset::Rigify.matches(Bone::Spine, "DEF-spine"));
        assert!(Preset::Vrm.matches(Bone::RightToeBase, "rightToes"));
        assert!(!Preset::Vrm.matches(Bone::RightToeBase, "leftToes"));
    }

    #[test]
    fn the_best_preset_maps_the_most_bones() {
        let ours: Vec<&str> = Bone::ALL.iter().map(|b| b.name()).collect();
        let (preset, map) = best_preset(&ours);
        assert_eq!(preset, Preset::Dance2gltf);
        assert_eq!(map[Bone::LeftLeg.index()], Some(Bone::LeftLeg.index()));
        let mixamo: Vec<String> = ours.iter().map(|n| format!("mixamorig:{n}")).collect();
        let mixamo: Vec<&str> = mixamo.iter().map(String::as_str).collect();
        assert_eq!(best_preset(&mixamo).0, Preset::Mixamo);
        let vrm: Vec<&str> = Bone::ALL.map(vrm).to_vec();
        let (preset, map) = best_preset(&vrm);
        assert_eq!(preset, Preset::Vrm);
        assert_eq!(map.iter().flatten().count(), BONE_COUNT);
        assert_eq!(Preset::from_name("rigify"), Some(Preset::Rigify));
    }
}
