//! What can go wrong while importing a capture: the BVH text, the skeleton
//! it describes, the sidecar, the song and the output folder. Every error
//! names the file it is about, and a parse error the line.

use std::path::PathBuf;

/// A BVH file that cannot be read, with the line it went wrong on.
#[derive(Debug, thiserror::Error)]
#[error("{}: line {line}: {kind}", path.display())]
pub struct BvhError {
    /// The file.
    pub path: PathBuf,
    /// The line (1-based) the problem is on; for a file that ends too early,
    /// its last line.
    pub line: usize,
    /// What is wrong.
    pub kind: BvhErrorKind,
}

/// The ways a BVH text can be malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BvhErrorKind {
    /// A keyword other than the one the grammar wants here.
    #[error("expected {expected}, found {found:?}")]
    Expected {
        /// What the grammar wants.
        expected: &'static str,
        /// What is there.
        found: String,
    },
    /// The file ends before the grammar is complete.
    #[error("the file ends early: expected {0}")]
    Eof(&'static str),
    /// A number that does not parse or is not finite.
    #[error("{0:?} is not a finite number")]
    Number(String),
    /// A channel name other than the six BVH has.
    #[error(
        "unknown channel {0:?} (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)"
    )]
    Channel(String),
    /// A joint lists a channel twice or more than six channels.
    #[error("joint {0:?}: {1}")]
    Channels(String, String),
    /// The hierarchy has no joints.
    #[error("the hierarchy has no joints")]
    NoJoints,
    /// A value outside what it can be.
    #[error("{0}")]
    Value(String),
    /// Fewer motion values than `Frames` times the channels announce.
    #[error(
        "truncated motion: {frames} frames of {channels} channels need {expected} values, found {found} (frame {} is incomplete)",
        found / (*channels).max(1)
    )]
    Truncated {
        /// Frames announced.
        frames: usize,
        /// Channels per frame.
        channels: usize,
        /// Values expected.
        expected: usize,
        /// Values found.
        found: usize,
    },
    /// More motion values than announced.
    #[error("more motion values than {frames} frames of {channels} channels")]
    Extra {
        /// Frames announced.
        frames: usize,
        /// Channels per frame.
        channels: usize,
    },
}

/// Why one capture could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    /// The BVH text is malformed.
    #[error(transparent)]
    Bvh(#[from] BvhError),
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The output folder could not be made.
    #[error("cannot make the output folder {}: {source}", path.display())]
    OutputFolder {
        /// The folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The skeleton's bone names match none of the known presets.
    #[error("{}: unknown skeleton: no bone for {bone} (names known: Mixamo, CMU, Rigify, dance2gltf)", path.display())]
    UnknownSkeleton {
        /// The BVH file.
        path: PathBuf,
        /// The first of our bones that the best matching preset lacks.
        bone: &'static str,
    },
    /// A bone that needs a tail (a child or an End Site) has none.
    #[error("{}: bone {bone:?} has no child and no End Site to end it", path.display())]
    NoTail {
        /// The BVH file.
        path: PathBuf,
        /// The bone, as the file names it.
        bone: String,
    },
    /// The head-above-feet direction is not along +Y or +Z.
    #[error("{}: cannot tell the up axis: the head is above the feet along ({:.2}, {:.2}, {:.2}), not along +Y or +Z", path.display(), direction[0], direction[1], direction[2])]
    UpAxis {
        /// The BVH file.
        path: PathBuf,
        /// Unit vector from the feet to the head top in the rest pose.
        direction: [f32; 3],
    },
    /// No unit makes the dancer 1.2 to 2.2 m tall.
    #[error(
        "{}: a dancer {:.3} units tall is not 1.2-2.2 m tall in any unit ({:.2} m in cm, {:.2} m in m, {:.2} m in mm, {:.2} m in inches)",
        path.display(), height, height / 100.0, height, height / 1000.0, height * 0.0254
    )]
    Height {
        /// The BVH file.
        path: PathBuf,
        /// Head top to feet in the rest pose, in the file's units.
        height: f32,
    },
    /// The motion takes a joint out of any finite place (numbers so large
    /// that the forward kinematics overflow).
    #[error("{}: frame {frame}: a joint is at no finite position", path.display())]
    NotFinite {
        /// The BVH file.
        path: PathBuf,
        /// The first such frame (at 25 fps).
        frame: usize,
    },
    /// No song beside the BVH.
    #[error("{}: no song beside it (looked for {stem}.wav, .mp3, .flac, .ogg, .oga, .m4a, .mp4, .aac)", path.display())]
    NoSong {
        /// The BVH file.
        path: PathBuf,
        /// Its stem.
        stem: String,
    },
    /// The song does not decode.
    #[error(transparent)]
    Audio(#[from] crate::audio::AudioError),
    /// The capture runs past the end of its song.
    #[error(
        "{}: the capture ({frames} frames at 25 fps from {offset:.2} s) runs past the end of its song ({song_frames} frames, {seconds:.2} s)",
        path.display()
    )]
    TooLong {
        /// The BVH file.
        path: PathBuf,
        /// Capture frames at 25 fps.
        frames: usize,
        /// Where the capture starts in the song, seconds.
        offset: f64,
        /// The song's length in 25 fps frames.
        song_frames: usize,
        /// The song's length in seconds.
        seconds: f64,
    },
    /// The sidecar is not valid.
    #[error("{}: {message}", path.display())]
    Sidecar {
        /// The sidecar file.
        path: PathBuf,
        /// What is wrong (names the field).
        message: String,
    },
    /// Neither the sidecar nor `--style` gives the dance's style.
    #[error("{}: no style: give it in {sidecar} (\"style\") or with --style", path.display())]
    NoStyle {
        /// The BVH file.
        path: PathBuf,
        /// The sidecar's name.
        sidecar: String,
    },
    /// An output file or folder could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The input folder is missing or holds no BVH.
    #[error("{}: {message}", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}
