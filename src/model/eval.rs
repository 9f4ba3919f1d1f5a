//! Validation of a model on dataset songs: the Eq. 10 metric per frame and
//! the joint speed of the generated dance next to the real one.

use crate::motion::target::DIMS;

use super::dataset_song::DatasetSong;
use super::infer::dance;
use super::metric::{joint_speed, metric_per_frame};
use super::network::Network;
use super::weights::Header;

/// How one song was danced.
#[derive(Clone, Debug)]
pub struct SongScore {
    /// Sequence name.
    pub name: String,
    /// Frames compared.
    pub frames: usize,
    /// Eq. 10 per frame: mean Euclidean distance of the 63 pose features (cm).
    pub metric_cm: f64,
    /// Eq. 10 per frame of the training mean pose held still: the score of
    /// a model that has collapsed to the mean (cm).
    pub mean_pose_cm: f64,
    /// Eq. 10 per frame of the real dance against itself half the song
    /// later: the score of a dance that moves as the real one does but out
    /// of step with this music (cm).
    pub out_of_step_cm: f64,
    /// Mean joint speed relative to the pelvis of the generated dance (cm/s).
    pub speed: f64,
    /// The same for the real dance.
    pub real_speed: f64,
}

/// A validation report over several songs.
#[derive(Clone, Debug)]
pub struct Report {
    /// One score per song.
    pub songs: Vec<SongScore>,
}

impl Report {
    /// Eq. 10 per frame over all songs' frames (cm).
    pub fn metric_cm(&self) -> f64 {
        self.frame_weighted(|s| s.metric_cm)
    }

    /// Eq. 10 per frame of the mean pose over all songs' frames (cm).
    pub fn mean_pose_cm(&self) -> f64 {
        self.frame_weighted(|s| s.mean_pose_cm)
    }

    /// Eq. 10 per frame of the real dances out of step over all songs'
    /// frames (cm).
    pub fn out_of_step_cm(&self) -> f64 {
        self.frame_weighted(|s| s.out_of_step_cm)
    }

    /// The mean of a per-song value weighted by the songs' frames (0 without
    /// frames).
    fn frame_weighted(&self, value: impl Fn(&SongScore) -> f64) -> f64 {
        let frames: usize = self.songs.iter().map(|s| s.frames).sum();
        let sum: f64 = self.songs.iter().map(|s| value(s) * s.frames as f64).sum();
        if frames == 0 {
            0.0
        } else {
            sum / frames as f64
        }
    }

    /// Lowest ratio of generated to real joint speed over the songs.
    pub fn min_speed_ratio(&self) -> f64 {
        self.songs
            .iter()
            .map(|s| s.speed / s.real_speed.max(1e-9))
            .fold(f64::INFINITY, f64::min)
    }

    /// The report as text lines, one per song and a total.
    pub fn table(&self) -> String {
        let mut out = String::from(
            "song          frames  Eq.10 cm/frame  mean pose cm/frame  real out of step  speed cm/s  real cm/s\n",
        );
        for s in &self.songs {
            out.push_str(&format!(
                "{:<12} {:>7} {:>15.2} {:>19.2} {:>17.2} {:>11.1} {:>10.1}\n",
                s.name,
                s.frames,
                s.metric_cm,
                s.mean_pose_cm,
                s.out_of_step_cm,
                s.speed,
                s.real_speed
            ));
        }
        let frames: usize = self.songs.iter().map(|s| s.frames).sum();
        out.push_str(&format!(
            "{:<12} {:>7} {:>15.2} {:>19.2} {:>17.2}\n",
            "all",
            frames,
            self.metric_cm(),
            self.mean_pose_cm(),
            self.out_of_step_cm()
        ));
        out
    }
}

/// Dances each song with a network in the song's own style (seed `seed`)
/// and scores the dance against the real one. Songs of styles the model was
/// not trained on are left out.
pub fn validate(network: &Network, header: &Header, songs: &[DatasetSong], seed: u64) -> Report {
    let mut scores = Vec::new();
    for song in songs.iter().filter(|s| header.dances(s.style)) {
        let danced = dance(network, header, &song.input, seed);
        let danced = &danced[song.start.min(danced.len())..];
        let n = danced.len().min(song.targets.len());
        let mut mean = [0.0f32; DIMS];
        mean.copy_from_slice(&header.stats.mean);
        let real = &song.targets[..n];
        let mut later = real.to_vec();
        later.rotate_left(n / 2);
        scores.push(SongScore {
            name: song.name.clone(),
            frames: n,
            metric_cm: metric_per_frame(&danced[..n], &song.targets[..n]),
            mean_pose_cm: metric_per_frame(&vec![mean; n], real),
            out_of_step_cm: metric_per_frame(&later, real),
            speed: joint_speed(&danced[..n]),
            real_speed: joint_speed(&song.targets[..n]),
        });
    }
    Report { songs: scores }
}
