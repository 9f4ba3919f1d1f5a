//! Synthetic dances, a glTF reader that evaluates the animation, a small BVH
//! parser, statistics.

use std::path::Path;

use dance2gltf::retarget::Motion;
use dance2gltf::skeleton::joint::*;
use glam::{Mat3, Quat, Vec3};

/// A deterministic pseudo-random number in [-1, 1) (xorshift).
pub struct Noise(u64);

impl Noise {
    pub fn new(seed: u64) -> Noise {
        Noise(seed.max(1))
    }
    pub fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
    pub fn vec3(&mut self, amplitude: f32) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * amplitude
    }
}

/// A synthetic dance (centimetres, right-handed, +Y up) with fixed bone
/// lengths: travelling and turning, swaying, arms waving, knees bending.
/// `noise` adds uniform noise of that amplitude (cm) to every point.
pub fn synthetic_motion(frames: usize, fps: f32, noise: f32) -> Motion {
    let mut rng = Noise::new(7);
    let frames = (0..frames)
        .map(|k| {
            let t = k as f32 / fps;
            let mut p = [Vec3::ZERO; POINTS];
            let hip_mid = Vec3::new(
                120.0 * (0.2 * t).sin(),
                95.0 + 3.0 * (2.0 * t).sin(),
                90.0 * (0.2 * t).cos(),
            );
            let body =
                Quat::from_rotation_y(0.7 * t) * Quat::from_rotation_x(0.12 * (1.1 * t).sin());
            p[WAIST_LEFT] = hip_mid + body * Vec3::new(12.0, 0.0, 0.0);
            p[WAIST_RIGHT] = hip_mid - body * Vec3::new(12.0, 0.0, 0.0);
            p[WAIST] = hip_mid + body * Vec3::new(0.0, 24.0, 0.0);
            let chest = body
                * Quat::from_rotation_y(0.35 * (1.3 * t).sin())
                * Quat::from_rotation_z(0.1 * (0.9 * t).sin());
            let neck = p[WAIST] + chest * Vec3::new(0.0, 26.0, 0.0);
            p[SHOULDER_LEFT] = neck + chest * Vec3::new(17.0, 0.0, 0.0);
            p[SHOULDER_RIGHT] = neck - chest * Vec3::new(17.0, 0.0, 0.0);
            let head = chest
                * Quat::from_rotation_x(0.2 * (0.7 * t).sin())
                * Quat::from_rotation_y(0.3 * (0.5 * t).sin());
            let head_mid = neck + head * Vec3::new(0.0, 20.0, 0.0);
            p[HEAD_LEFT] = head_mid + head * Vec3::new(5.5, 0.0, 0.0);
            p[HEAD_RIGHT] = head_mid - head * Vec3::new(5.5, 0.0, 0.0);
            for (side, sign) in [(0usize, 1.0f32), (1, -1.0)] {
                let [sh, el, wr, ha, dir] = if side == 0 {
                    [
                        SHOULDER_LEFT,
                        ELBOW_LEFT,
                        WRIST_LEFT,
                        HAND_LEFT,
                        HAND_DIRECTION_B,
                    ]
                } else {
                    [
                        SHOULDER_RIGHT,
                        ELBOW_RIGHT,
                        WRIST_RIGHT,
                        HAND_RIGHT,
                        HAND_DIRECTION_A,
                    ]
                };
                let phase = t * 2.0 + side as f32;
                let upper = chest
                    * Quat::from_rotation_z(sign * (-0.9 + 0.6 * phase.sin()))
                    * Quat::from_rotation_y(sign * -0.4 * (0.5 * phase).cos());
                p[el] = p[sh] + upper * Vec3::new(sign * 28.0, 0.0, 0.0);
                let bend = 0.2 + 0.6 * (1.0 + (1.5 * phase).sin());
                let fore = upper * Quat::from_rotation_y(-sign * bend);
                p[wr] = p[el] + fore * Vec3::new(sign * 25.0, 0.0, 0.0);
                let hand = fore * Quat::from_rotation_z(sign * 0.3 * phase.cos());
                p[ha] = p[wr] + hand * Vec3::new(sign * 9.0, 0.0, 0.0);
                p[dir] = p[ha] + hand * Vec3::new(sign * 2.0, 0.0, 4.0);

                let [hip, kn, an, he, to] = if side == 0 {
                    [WAIST_LEFT, KNEE_LEFT, ANKLE_LEFT, HEEL_LEFT, TOE_LEFT]
                } else {
                    [WAIST_RIGHT, KNEE_RIGHT, ANKLE_RIGHT, HEEL_RIGHT, TOE_RIGHT]
                };
                let swing = 0.4 * (1.8 * t + side as f32 * 3.1).sin();
                let thigh =
                    body * Quat::from_rotation_x(-swing) * Quat::from_rotation_z(sign * 0.05);
                p[kn] = p[hip] + thigh * Vec3::new(0.0, -42.0, 0.0);
                let knee = 0.15 + 0.35 * (1.0 + (1.8 * t + side as f32 * 3.1 + 1.0).sin());
                let shin = thigh * Quat::from_rotation_x(knee);
                p[an] = p[kn] + shin * Vec3::new(0.0, -40.0, 0.0);
                let foot = shin * Quat::from_rotation_x(-0.2 * (1.8 * t).sin());
                p[to] = p[an] + foot * Vec3::new(0.0, -8.0, 14.0);
                p[he] = p[an] + foot * Vec3::new(0.0, -7.0, -5.0);
            }
            for q in &mut p {
                *q += rng.vec3(noise);
            }
            p
        })
        .collect();
    Motion { frames, fps }
}

/// Mean, 95th percentile and maximum of a set of values.
pub fn stats(values: &mut [f32]) -> (f32, f32, f32) {
    values.sort_by(f32::total_cmp);
    let mean = values.iter().map(|v| *v as f64).sum::<f64>() / values.len() as f64;
    let p95 = values[((values.len() as f64 * 0.95) as usize).min(values.len() - 1)];
    (mean as f32, p95, *values.last().unwrap())
}

/// A node's local transform.
#[derive(Clone, Copy, Debug)]
pub struct Trs {
    pub t: Vec3,
    pub r: Quat,
}

/// A glTF file read back with the `gltf` crate: node names, parents, rest
/// transforms and the sampled animation.
pub struct ReadGltf {
    pub names: Vec<String>,
    pub parents: Vec<Option<usize>>,
    pub rest: Vec<Trs>,
    pub times: Vec<f32>,
    /// Per node: translation keys (if animated) and rotation keys.
    pub translations: Vec<Option<Vec<Vec3>>>,
    pub rotations: Vec<Option<Vec<Quat>>>,
    /// The scene's extras.
    pub extras: serde_json::Value,
    /// Each node's extras (Null where it has none).
    pub node_extras: Vec<serde_json::Value>,
}

pub fn read_gltf(path: &Path) -> ReadGltf {
    let bytes = std::fs::read(path).unwrap();
    let doc = gltf::Gltf::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let buffers: Vec<Vec<u8>> = doc
        .buffers()
        .map(|b| match b.source() {
            gltf::buffer::Source::Bin => doc.blob.clone().expect("GLB without BIN chunk"),
            gltf::buffer::Source::Uri(uri) => {
                std::fs::read(path.parent().unwrap().join(uri)).unwrap()
            }
        })
        .collect();
    let n = doc.nodes().count();
    let mut parents = vec![None; n];
    for node in doc.nodes() {
        for c in node.children() {
            parents[c.index()] = Some(node.index());
        }
    }
    let rest = doc
        .nodes()
        .map(|node| {
            let (t, r, _) = node.transform().decomposed();
            Trs {
                t: Vec3::from_array(t),
                r: Quat::from_array(r),
            }
        })
        .collect();
    let names = doc
        .nodes()
        .map(|n| n.name().unwrap_or("").to_string())
        .collect();
    assert_eq!(doc.animations().count(), 1, "one animation");
    let anim = doc.animations().next().unwrap();
    let mut times = Vec::new();
    let mut translations = vec![None; n];
    let mut rotations = vec![None; n];
    for ch in anim.channels() {
        assert_eq!(
            ch.sampler().interpolation(),
            gltf::animation::Interpolation::Linear
        );
        let reader = ch.reader(|b| Some(&buffers[b.index()]));
        times = reader.read_inputs().unwrap().collect();
        let node = ch.target().node().index();
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(it) => {
                translations[node] = Some(it.map(Vec3::from_array).collect());
            }
            gltf::animation::util::ReadOutputs::Rotations(it) => {
                rotations[node] = Some(it.into_f32().map(Quat::from_array).collect());
            }
            _ => panic!("unexpected channel"),
        }
    }
    let extras = doc
        .scenes()
        .next()
        .and_then(|s| {
            s.extras()
                .as_ref()
                .map(|r| serde_json::from_str(r.get()).unwrap())
        })
        .unwrap_or(serde_json::Value::Null);
    let node_extras = doc
        .nodes()
        .map(|node| {
            node.extras().as_ref().map_or(serde_json::Value::Null, |r| {
                serde_json::from_str(r.get()).unwrap()
            })
        })
        .collect();
    ReadGltf {
        names,
        parents,
        rest,
        times,
        translations,
        rotations,
        extras,
        node_extras,
    }
}

/// A foot node's contacts as the glTF extras give them: (part, first frame,
/// last frame) for the heel's and then the toe's.
pub fn foot_contacts(extras: &serde_json::Value) -> Vec<(&'static str, usize, usize)> {
    let mut out = Vec::new();
    for part in ["heel", "toe"] {
        let ranges = extras["contacts"][part]
            .as_array()
            .unwrap_or_else(|| panic!("no {part} contacts in {extras}"));
        for r in ranges {
            let (a, b) = (r[0].as_u64().unwrap(), r[1].as_u64().unwrap());
            assert!(a <= b, "{r}");
            out.push((part, a as usize, b as usize));
        }
    }
    out
}

impl ReadGltf {
    /// World positions of every node at key `k`.
    pub fn world_positions(&self, k: usize) -> Vec<Vec3> {
        let n = self.names.len();
        let mut world: Vec<Option<(Vec3, Quat)>> = vec![None; n];
        fn eval(
            g: &ReadGltf,
            i: usize,
            k: usize,
            world: &mut Vec<Option<(Vec3, Quat)>>,
        ) -> (Vec3, Quat) {
            if let Some(w) = world[i] {
                return w;
            }
            let t = g.translations[i].as_ref().map_or(g.rest[i].t, |v| v[k]);
            let r = g.rotations[i].as_ref().map_or(g.rest[i].r, |v| v[k]);
            let w = match g.parents[i] {
                None => (t, r),
                Some(p) => {
                    let (pt, pr) = eval(g, p, k, world);
                    (pt + pr * t, pr * r)
                }
            };
            world[i] = Some(w);
            w
        }
        (0..n).map(|i| eval(self, i, k, &mut world).0).collect()
    }
}

/// A BVH file read back: joints (name, parent, offset, channel count) and
/// frames of channel values.
pub struct ReadBvh {
    pub names: Vec<String>,
    pub parents: Vec<Option<usize>>,
    pub offsets: Vec<Vec3>,
    pub channels: Vec<Vec<String>>,
    pub frame_time: f64,
    pub frames: Vec<Vec<f32>>,
}

pub fn read_bvh(text: &str) -> ReadBvh {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    assert_eq!(lines.next(), Some("HIERARCHY"));
    let mut bvh = ReadBvh {
        names: vec![],
        parents: vec![],
        offsets: vec![],
        channels: vec![],
        frame_time: 0.0,
        frames: vec![],
    };
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut in_end_site = false;
    for line in lines.by_ref() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words[0] {
            "ROOT" | "JOINT" => {
                assert_eq!(words.len(), 2, "name only on a {} line: {line}", words[0]);
                bvh.parents.push(stack.last().copied().flatten());
                bvh.names.push(words[1].to_string());
                bvh.offsets.push(Vec3::ZERO);
                bvh.channels.push(vec![]);
            }
            "End" => in_end_site = true,
            "{" => {
                assert_eq!(words.len(), 1, "a brace alone on its line");
                stack.push(if in_end_site {
                    None
                } else {
                    Some(bvh.names.len() - 1)
                });
            }
            "}" => {
                stack.pop();
                in_end_site = false;
                if stack.is_empty() {
                    break;
                }
            }
            "OFFSET" if !in_end_site => {
                let v: Vec<f32> = words[1..].iter().map(|w| w.parse().unwrap()).collect();
                *bvh.offsets.last_mut().unwrap() = Vec3::new(v[0], v[1], v[2]);
            }
            "OFFSET" => {}
            "CHANNELS" => {
                let n: usize = words[1].parse().unwrap();
                assert_eq!(words.len(), n + 2);
                *bvh.channels.last_mut().unwrap() =
                    words[2..].iter().map(|s| s.to_string()).collect();
            }
            other => panic!("unexpected BVH line {other}"),
        }
    }
    assert_eq!(lines.next(), Some("MOTION"));
    let count: usize = lines
        .next()
        .unwrap()
        .strip_prefix("Frames:")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    bvh.frame_time = lines
        .next()
        .unwrap()
        .strip_prefix("Frame Time:")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    bvh.frames = lines
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    assert_eq!(bvh.frames.len(), count);
    bvh
}

impl ReadBvh {
    /// World positions (centimetres) of every joint at frame `k`.
    pub fn world_positions(&self, k: usize) -> Vec<Vec3> {
        let values = &self.frames[k];
        let mut at = 0;
        let mut world: Vec<(Vec3, Quat)> = Vec::new();
        for i in 0..self.names.len() {
            let mut pos = self.offsets[i];
            let mut rot = Mat3::IDENTITY;
            for ch in &self.channels[i] {
                let v = values[at];
                at += 1;
                match ch.as_str() {
                    "Xposition" => pos.x += v,
                    "Yposition" => pos.y += v,
                    "Zposition" => pos.z += v,
                    "Xrotation" => rot *= Mat3::from_rotation_x(v.to_radians()),
                    "Yrotation" => rot *= Mat3::from_rotation_y(v.to_radians()),
                    "Zrotation" => rot *= Mat3::from_rotation_z(v.to_radians()),
                    other => panic!("channel {other}"),
                }
            }
            let r = Quat::from_mat3(&rot);
            world.push(match self.parents[i] {
                None => (pos, r),
                Some(p) => (world[p].0 + world[p].1 * pos, world[p].1 * r),
            });
        }
        world.into_iter().map(|w| w.0).collect()
    }
}
