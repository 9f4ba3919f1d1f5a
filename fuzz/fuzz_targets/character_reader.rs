//! The character reader on arbitrary bytes: whatever a file holds, reading
//! it as a character gives a character or an error, never a panic, a hang
//! or an allocation of what a header claims; a character it gives has
//! every mapped bone on a node of its rig; and a VRM Animation's dance read
//! back from it ([`dance2gltf::retarget::played`]) is a dance or an error.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // Relative URIs point into an empty folder: no file is read.
    let folder = Path::new("/nonexistent-dance2gltf-fuzz");
    if let Ok((document, rig, vrm, humanoid)) = dance2gltf::character::parse(data, folder) {
        assert!(humanoid.bones.iter().flatten().all(|&n| n < rig.nodes.len()));
        assert!(humanoid.height.is_finite());
        let character = dance2gltf::character::Character {
            path: folder.to_path_buf(),
            document,
            rig,
            vrm,
            humanoid,
        };
        if let Ok(played) = dance2gltf::retarget::played::read(&character) {
            assert!(!played.clip.poses.is_empty());
            assert!(played.clip.fps > 0.0 && played.clip.fps.is_finite());
        }
    }
});
