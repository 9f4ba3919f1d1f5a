//! Checks of the motion stage on the real dataset (`../shared/dataset`, or the
//! folder named by `DANCE2GLTF_DATA`).

use std::path::PathBuf;
use std::sync::OnceLock;

use dance2gltf::motion::{self, Sequence};

fn data_dir() -> PathBuf {
    match std::env::var_os("DANCE2GLTF_DATA") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/dataset")),
    }
}

fn all() -> &'static [Sequence] {
    static ALL: OnceLock<Vec<Sequence>> = OnceLock::new();
    ALL.get_or_init(|| motion::load_all(&data_dir()).expect("dataset loads"))
}

#[test]
fn all_sequences_load_with_their_length_and_no_nan() {
    let dir = data_dir();
    let seqs = all();
    assert_eq!(seqs.len(), 40, "sequences in {}", dir.display());
    let mut frames = 0;
    for seq in seqs {
        let text = std::fs::read_to_string(dir.join(&seq.name).join("skeletons.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let length = json["length"].as_u64().unwrap() as usize;
        assert_eq!(seq.frames(), length, "{}", seq.name);
        assert_eq!(seq.center.len(), length, "{}", seq.name);
        assert!(
            seq.start_position + seq.frames() <= seq.end_position + 1,
            "{}",
            seq.name
        );
        assert!(seq.audio.is_file(), "{}", seq.name);
        let world = seq.world_joints();
        assert!(
            world.iter().flatten().flatten().all(|v| v.is_finite()),
            "{}",
            seq.name
        );
        frames += length;
    }
    println!("{} sequences, {frames} frames", seqs.len());
}
