//! The BVH parser: the HIERARCHY (joints with their OFFSETs, channel lists in
//! any order and of any length up to six, End Sites) and the MOTION (frame
//! count, frame time and one row of channel values per frame).
//!
//! The parser is iterative (no recursion on nesting depth) and checks every
//! number, so no input makes it panic; each error names the file's line.

use std::path::Path;

use glam::DVec3;

use super::error::{BvhError, BvhErrorKind};

/// Longest frame time accepted, seconds (one frame a second is already far
/// slower than any capture).
const MAX_FRAME_TIME: f64 = 1.0;

/// One of the six BVH channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X, degrees.
    Xrotation,
    /// Rotation about Y, degrees.
    Yrotation,
    /// Rotation about Z, degrees.
    Zrotation,
}

impl Channel {
    fn parse(s: &str) -> Option<Channel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }

    /// The axis (0 X, 1 Y, 2 Z) the channel moves or turns about.
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }

    /// True for the three position channels.
    pub fn is_position(self) -> bool {
        matches!(
            self,
            Channel::Xposition | Channel::Yposition | Channel::Zposition
        )
    }
}

/// One joint of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The name as the file gives it.
    pub name: String,
    /// Index of the parent joint; `None` for a root.
    pub parent: Option<usize>,
    /// The joint's head relative to its parent's, in the file's units.
    pub offset: DVec3,
    /// The joint's channels in the order of the motion rows.
    pub channels: Vec<Channel>,
    /// Index of the joint's first channel in a motion row.
    pub first_channel: usize,
    /// The End Site's offset from the joint's head, if it has one.
    pub end_site: Option<DVec3>,
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The joints, every parent before its children (the file's order).
    pub joints: Vec<Joint>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Values per motion row (the sum of every joint's channels).
    pub channels: usize,
    /// The motion rows, `frames() * channels` values.
    pub values: Vec<f64>,
}

impl Bvh {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.values.len().checked_div(self.channels).unwrap_or(0)
    }

    /// The values of one frame.
    pub fn row(&self, frame: usize) -> &[f64] {
        &self.values[frame * self.channels..(frame + 1) * self.channels]
    }

    /// Indices of a joint's children, in the file's order.
    pub fn children(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.joints.len()).filter(move |&j| self.joints[j].parent == Some(joint))
    }
}

/// A cursor over the whitespace-separated words of a text, with their lines.
struct Words<'a> {
    words: Vec<(usize, &'a str)>,
    at: usize,
    last_line: usize,
}

impl<'a> Words<'a> {
    fn new(text: &'a str) -> Words<'a> {
        let mut words = Vec::new();
        let mut last_line = 1;
        for (i, line) in text.lines().enumerate() {
            last_line = i + 1;
            words.extend(line.split_whitespace().map(|w| (i + 1, w)));
        }
        Words {
            words,
            at: 0,
            last_line,
        }
    }

    fn peek(&self) -> Option<(usize, &'a str)> {
        self.words.get(self.at).copied()
    }

    fn next(&mut self, what: &'static str) -> Result<(usize, &'a str), Failure> {
        let w = self
            .peek()
            .ok_or((self.last_line, BvhErrorKind::Eof(what)))?;
        self.at += 1;
        Ok(w)
    }

    /// The next word, which must be `keyword` (any case).
    fn expect(&mut self, keyword: &'static str) -> Result<usize, Failure> {
        let (line, w) = self.next(keyword)?;
        if w.eq_ignore_ascii_case(keyword) {
            Ok(line)
        } else {
            Err((
                line,
                BvhErrorKind::Expected {
                    expected: keyword,
                    found: w.to_string(),
                },
            ))
        }
    }

    /// The rest of the current word's line, from the next word on, joined
    /// by single spaces (a joint's name may hold spaces).
    fn rest_of_line(&mut self, what: &'static str) -> Result<(usize, String), Failure> {
        let (line, first) = self.next(what)?;
        let mut name = first.to_string();
        while let Some((l, w)) = self.peek() {
            if l != line {
                break;
            }
            name.push(' ');
            name.push_str(w);
            self.at += 1;
        }
        Ok((line, name))
    }

    fn number(&mut self, what: &'static str) -> Result<(usize, f64), Failure> {
        let (line, w) = self.next(what)?;
        parse_number(w)
            .map(|v| (line, v))
            .ok_or((line, BvhErrorKind::Number(w.to_string())))
    }

    fn vec3(&mut self, what: &'static str) -> Result<DVec3, Failure> {
        Ok(DVec3::new(
            self.number(what)?.1,
            self.number(what)?.1,
            self.number(what)?.1,
        ))
    }
}

/// A finite number, or `None`.
fn parse_number(w: &str) -> Option<f64> {
    w.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parses the text of a BVH file; `path` only names the file in errors.
pub fn parse(path: &Path, text: &str) -> Result<Bvh, BvhError> {
    parse_words(text).map_err(|(line, kind)| BvhError {
        path: path.to_path_buf(),
        line,
        kind,
    })
}

/// What the hierarchy parser is inside of.
enum Open {
    /// A joint (its index).
    Joint(usize),
    /// An End Site of a joint.
    EndSite,
}

/// A parse failure: the line, and what is wrong there.
type Failure = (usize, BvhErrorKind);

fn parse_words(text: &str) -> Result<Bvh, Failure> {
    let mut w = Words::new(text);
    w.expect("HIERARCHY")?;
    let (joints, channels) = hierarchy(&mut w)?;
    let (frame_time, values) = motion(&mut w, channels)?;
    Ok(Bvh {
        joints,
        frame_time,
        channels,
        values,
    })
}

/// The HIERARCHY section up to and including `MOTION`: the joints, parents
/// before children, and the number of channels a frame holds.
fn hierarchy(w: &mut Words) -> Result<(Vec<Joint>, usize), Failure> {
    let mut joints: Vec<Joint> = Vec::new();
    let mut channels = 0usize;
    let mut stack: Vec<Open> = Vec::new();
    loop {
        let (line, word) = w.peek().ok_or((
            w.last_line,
            BvhErrorKind::Eof(if stack.is_empty() { "MOTION" } else { "}" }),
        ))?;
        let upper = word.to_ascii_uppercase();
        match (upper.as_str(), stack.last()) {
            ("MOTION", None) => {
                if joints.is_empty() {
                    return Err((line, BvhErrorKind::NoJoints));
                }
                w.at += 1;
                return Ok((joints, channels));
            }
            ("ROOT", None) | ("JOINT", Some(Open::Joint(_))) => {
                w.at += 1;
                let parent = match stack.last() {
                    Some(Open::Joint(p)) => Some(*p),
                    _ => None,
                };
                let joint = joint(w, parent, channels)?;
                channels += joint.channels.len();
                joints.push(joint);
                stack.push(Open::Joint(joints.len() - 1));
            }
            ("END", Some(Open::Joint(j))) => {
                let j = *j;
                w.at += 1;
                let offset = end_site(w)?;
                if joints[j].end_site.is_some() {
                    return Err((
                        line,
                        BvhErrorKind::Value(format!(
                            "joint {:?} has two End Sites",
                            joints[j].name
                        )),
                    ));
                }
                joints[j].end_site = Some(offset);
                stack.push(Open::EndSite);
            }
            ("}", Some(_)) => {
                w.at += 1;
                stack.pop();
            }
            _ => {
                let expected = match stack.last() {
                    None => "ROOT or MOTION",
                    Some(Open::Joint(_)) => "JOINT, End Site or }",
                    Some(Open::EndSite) => "}",
                };
                return Err((
                    line,
                    BvhErrorKind::Expected {
                        expected,
                        found: word.to_string(),
                    },
                ));
            }
        }
    }
}

/// A joint after its ROOT or JOINT keyword: its name, `{`, its OFFSET and
/// its CHANNELS (at most 6, none twice), the first of which is channel
/// `first_channel` of a frame.
fn joint(w: &mut Words, parent: Option<usize>, first_channel: usize) -> Result<Joint, Failure> {
    let (_, name) = w.rest_of_line("a joint name")?;
    w.expect("{")?;
    w.expect("OFFSET")?;
    let offset = w.vec3("the OFFSET's numbers")?;
    w.expect("CHANNELS")?;
    let (cl, count) = w.next("the channel count")?;
    let count: usize = count.parse().ok().filter(|&n| n <= 6).ok_or_else(|| {
        (
            cl,
            BvhErrorKind::Channels(
                name.clone(),
                format!("{count:?} is not a channel count (0 to 6)"),
            ),
        )
    })?;
    let mut list = Vec::with_capacity(count);
    for _ in 0..count {
        let (l, c) = w.next("a channel name")?;
        let c = Channel::parse(c).ok_or((l, BvhErrorKind::Channel(c.to_string())))?;
        if list.contains(&c) {
            return Err((
                l,
                BvhErrorKind::Channels(name.clone(), format!("{c:?} is listed twice")),
            ));
        }
        list.push(c);
    }
    Ok(Joint {
        name,
        parent,
        offset,
        first_channel,
        channels: list,
        end_site: None,
    })
}

/// An End Site after its END keyword, up to its OFFSET: the offset.
fn end_site(w: &mut Words) -> Result<DVec3, Failure> {
    w.expect("Site")?;
    w.expect("{")?;
    w.expect("OFFSET")?;
    w.vec3("the End Site's OFFSET")
}

/// The MOTION section after its keyword: the frame time and every frame's
/// `channels` values, as many as the frame count announces (never trusted
/// with memory: the values grow as they come).
fn motion(w: &mut Words, channels: usize) -> Result<(f64, Vec<f64>), Failure> {
    w.expect("Frames:")?;
    let (fl, frames) = w.next("the frame count")?;
    let frames: usize = frames.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
        (
            fl,
            BvhErrorKind::Value(format!("{frames:?} is not a frame count (1 or more)")),
        )
    })?;
    w.expect("Frame")?;
    w.expect("Time:")?;
    let (tl, frame_time) = w.number("the frame time")?;
    if !(frame_time > 0.0 && frame_time <= MAX_FRAME_TIME) {
        return Err((
            tl,
            BvhErrorKind::Value(format!(
                "frame time {frame_time} s is not between 0 and {MAX_FRAME_TIME} s"
            )),
        ));
    }
    let expected = frames.saturating_mul(channels);
    let mut values = Vec::with_capacity(expected.min(w.words.len() - w.at));
    while let Some((line, word)) = w.peek() {
        if values.len() == expected {
            return Err((line, BvhErrorKind::Extra { frames, channels }));
        }
        w.at += 1;
        values.push(parse_number(word).ok_or((line, BvhErrorKind::Number(word.to_string())))?);
    }
    if values.len() < expected {
        return Err((
            w.last_line,
            BvhErrorKind::Truncated {
                frames,
                channels,
                expected,
                found: values.len(),
            },
        ));
    }
    if channels == 0 {
        return Err((
            tl,
            BvhErrorKind::Value("no joint has channels: the file has no motion".into()),
        ));
    }
    Ok((frame_time, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 90 0 0 0 0 10 0 0
1 90 0 0 0 0 20 0 0
";

    fn parse_str(s: &str) -> Result<Bvh, BvhError> {
        parse(Path::new("t.bvh"), s)
    }

    #[test]
    fn reads_a_small_file() {
        let bvh = parse_str(SMALL).unwrap();
        assert_eq!(bvh.joints.len(), 2);
        assert_eq!(bvh.joints[1].parent, Some(0));
        assert_eq!(bvh.joints[1].first_channel, 6);
        assert_eq!(bvh.joints[1].channels[0], Channel::Xrotation);
        assert_eq!(bvh.joints[1].end_site, Some(DVec3::new(0.0, 5.0, 0.0)));
        assert_eq!(bvh.frames(), 2);
        assert_eq!(bvh.row(1)[6], 20.0);
    }

    #[test]
    fn truncated_motion_names_the_last_line() {
        let cut = &SMALL[..SMALL.len() - 6];
        let err = parse_str(cut).unwrap_err();
        assert!(
            matches!(err.kind, BvhErrorKind::Truncated { found: 16, .. }),
            "{err}"
        );
        assert_eq!(err.line, 20);
        let err = parse_str(&SMALL[..SMALL.find("MOTION").unwrap()]).unwrap_err();
        assert_eq!(err.kind, BvhErrorKind::Eof("MOTION"));
    }

    #[test]
    fn bad_numbers_and_channels_name_their_line() {
        let err = parse_str(&SMALL.replace("OFFSET 0 10 0", "OFFSET 0 ten 0")).unwrap_err();
        assert_eq!(
            (err.line, err.kind),
            (8, BvhErrorKind::Number("ten".into()))
        );
        let err = parse_str(&SMALL.replace("1 90 0", "1 nan 0")).unwrap_err();
        assert_eq!(err.line, 20);
        let err =
            parse_str(&SMALL.replace("Xrotation Zrotation", "Wrotation Zrotation")).unwrap_err();
        assert_eq!(err.kind, BvhErrorKind::Channel("Wrotation".into()));
    }

    #[test]
    fn any_prefix_of_a_file_is_an_error_not_a_panic() {
        for end in 0..SMALL.len() - 1 {
            if SMALL.is_char_boundary(end) {
                let _ = parse_str(&SMALL[..end]);
            }
        }
        // Words swapped, dropped and doubled at random.
        let words: Vec<&str> = SMALL.split_whitespace().collect();
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        for _ in 0..2000 {
            let mut w = words.clone();
            for _ in 0..3 {
                let (i, j) = (next(w.len()), next(w.len()));
                match next(3) {
                    0 => w.swap(i, j),
                    1 => {
                        w.remove(i);
                    }
                    _ => w.insert(i, words[j % words.len()]),
                }
            }
            if let Ok(bvh) = parse_str(&w.join("\n")) {
                assert_eq!(bvh.values.len(), bvh.frames() * bvh.channels);
            }
        }
        let deep = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n".to_string()
            + &"JOINT b\n{\nOFFSET 0 0 0\nCHANNELS 0\n".repeat(100_000);
        assert!(parse_str(&deep).is_err());
    }
}
