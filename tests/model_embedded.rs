//! The pretrained models built into the binary dance a generated song: one
//! frame per music frame, finite values, joints that move, and a different
//! dance for another seed.

use dance2gltf::audio::{self, synth};
use dance2gltf::features::analyze;
use dance2gltf::model::Dancer;
use dance2gltf::model::metric::joint_speed;
use dance2gltf::motion::Style;
use dance2gltf::motion::target::{DIMS, world_joints};

#[test]
fn every_style_dances_a_generated_song() {
    let tune = synth::Tune {
        bpm: 100.0,
        beats_per_bar: 3,
        seconds: 15.0,
        sample_rate: audio::SAMPLE_RATE,
    };
    let analysis = analyze(&audio::Audio::from_samples(synth::synthesize(&tune))).unwrap();
    for style in Style::DATASET {
        let dancer = Dancer::embedded(style).unwrap();
        assert_eq!(dancer.style(), style);
        let dance = dancer.dance(&analysis, 1);
        assert_eq!(dance.len(), analysis.frames(), "{}", style.name());
        assert!(
            dance.iter().flatten().all(|v| v.is_finite()),
            "{}",
            style.name()
        );
        assert_eq!(dance[0].len(), DIMS);
        let speed = joint_speed(&dance);
        println!("{}: joint speed {speed:.1} cm/s", style.name());
        // Moving, not swaying (the collapsed model of the paper's loss alone
        // managed about 1 cm/s); whether it moves as much as a real dance is
        // the collapse check of tests/study_model.rs.
        assert!(
            speed > 5.0,
            "{}: joints do not move ({speed} cm/s)",
            style.name()
        );
        let world = world_joints(&dance, Default::default());
        assert_eq!(world.len(), dance.len());
        assert!(world.iter().flatten().flatten().all(|v| v.is_finite()));
        let other = dancer.dance(&analysis, 2);
        assert_ne!(dance, other, "{}: the seed changes nothing", style.name());
    }
}
