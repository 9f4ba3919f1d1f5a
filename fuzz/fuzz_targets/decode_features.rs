//! Decoding and music analysis on arbitrary bytes: whatever a file holds,
//! the audio and features stages return a result or an error, never a
//! panic, a hang or a non-finite feature.
//!
//! The first byte picks the extension the file is given (the decoder's
//! format hint), the rest are the file's contents.

#![no_main]

use std::path::PathBuf;

use libfuzzer_sys::fuzz_target;

const EXTENSIONS: [&str; 5] = ["wav", "mp3", "ogg", "flac", "m4a"];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let ext = EXTENSIONS[usize::from(pick) % EXTENSIONS.len()];
    let path: PathBuf = std::env::temp_dir().join(format!(
        "dance2gltf-fuzz-{}.{ext}",
        std::process::id()
    ));
    std::fs::write(&path, bytes).expect("write the input");
    if let Ok((audio, analysis)) = dance2gltf::features::analyze_file(&path) {
        assert!(audio.samples.iter().all(|s| s.is_finite()));
        let (table, _) = analysis.table(dance2gltf::features::Width::Full);
        assert!(table.as_slice().iter().all(|v| v.is_finite()));
    }
    let _ = std::fs::remove_file(&path);
});
