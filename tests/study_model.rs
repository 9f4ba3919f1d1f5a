//! The embedded models on the dataset's validation songs: no collapse to a
//! mean pose. The generated dance moves its joints (relative to the pelvis)
//! at least 60% as fast as the real dance to the same song, steadily rather
//! than in jumps, and dances to two different songs differ more than two
//! dances to one song with different seeds.

mod common;

use dance2gltf::model::Dancer;
use dance2gltf::model::dataset_song::DatasetSong;
use dance2gltf::model::eval::validate;
use dance2gltf::model::metric::{joint_speed, metric_per_frame};
use dance2gltf::motion::load_sequence;
use dance2gltf::motion::split::VALIDATION;
use dance2gltf::motion::target::Target;

fn validation_songs() -> Vec<DatasetSong> {
    let dir = common::dataset_dir();
    let model = dance2gltf::model::weights::pretrained().unwrap();
    VALIDATION
        .iter()
        .map(|name| {
            let seq = load_sequence(&dir, name).unwrap();
            let slot = model.header.slot(seq.style).unwrap();
            DatasetSong::prepare(&seq, slot).unwrap()
        })
        .collect()
}

/// The embedded model's dance of the song over the frames of the real one.
fn dance(song: &DatasetSong, seed: u64) -> Vec<Target> {
    let dancer = Dancer::embedded(song.style).unwrap();
    let all = dancer.dance_input(&song.input, seed);
    all[song.start..song.start + song.targets.len()].to_vec()
}

/// The 99th percentile of the joint speed from one frame to the next (cm/s).
fn fastest_frames(frames: &[Target]) -> f64 {
    let mut speeds: Vec<f64> = frames.windows(2).map(joint_speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds[speeds.len() * 99 / 100]
}

#[test]
fn validation_dances_move_at_least_60_percent_as_fast_as_the_real_ones_and_steadily() {
    let songs = validation_songs();
    let model = Dancer::embedded(songs[0].style).unwrap();
    let report = validate(&model.model().network, &model.model().header, &songs, 1);
    print!(
        "embedded model on the validation songs (seed 1):\n{}",
        report.table()
    );
    for song in &songs {
        let d = dance(song, 1);
        let (speed, real) = (joint_speed(&d), joint_speed(&song.targets));
        println!(
            "{}: generated {speed:.1} cm/s, real {real:.1} cm/s ({:.0}%)",
            song.name,
            100.0 * speed / real
        );
        assert!(
            speed >= 0.6 * real,
            "{}: {speed:.1} < 60% of {real:.1} cm/s",
            song.name
        );
        // Steadily: the fastest frames are not much faster than the real
        // dance's, which a dance that stands and jumps would be.
        let (fast, real_fast) = (fastest_frames(&d), fastest_frames(&song.targets));
        println!(
            "{}: 99th percentile of frame speed {fast:.1} cm/s, real {real_fast:.1}",
            song.name
        );
        assert!(
            fast <= 1.5 * real_fast,
            "{}: moves in jumps ({fast:.1} against {real_fast:.1} cm/s)",
            song.name
        );
    }
}

#[test]
fn dances_to_two_songs_differ_more_than_two_seeds_of_one_song() {
    let songs = validation_songs();
    let danced: Vec<Vec<Target>> = songs.iter().map(|s| dance(s, 1)).collect();
    for (i, song) in songs.iter().enumerate() {
        let seeds = metric_per_frame(&danced[i], &dance(song, 2));
        for (j, other) in songs.iter().enumerate().filter(|&(j, _)| j != i) {
            let songs_apart = metric_per_frame(&danced[i], &danced[j]);
            println!(
                "{} vs {}: {songs_apart:.2} cm/frame apart; {} seed 1 vs 2: {seeds:.2}",
                song.name, other.name, song.name
            );
            assert!(
                songs_apart > seeds,
                "{} and {} dance closer ({songs_apart:.2}) than two seeds of {} ({seeds:.2})",
                song.name,
                other.name,
                song.name
            );
        }
    }
}
