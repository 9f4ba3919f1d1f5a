//! The character reader on arbitrary bytes: whatever a file holds, reading
//! it as a character gives a character or an error, never a panic, a hang
//! or an allocation of what a header claims; a character it gives has
//! every mapped bone on a node of its rig.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // Relative URIs point into an empty folder: no file is read.
    let folder = Path::new("/nonexistent-dance2gltf-fuzz");
    if let Ok((_, rig, _, humanoid)) = dance2gltf::character::parse(data, folder) {
        assert!(humanoid.bones.iter().flatten().all(|&n| n < rig.nodes.len()));
        assert!(humanoid.height.is_finite());
    }
});
