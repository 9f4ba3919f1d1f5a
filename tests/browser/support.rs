//! Helpers of the browser tests: running a plan of checks in headless
//! Chromium (tests/browser/check.mjs), reading its report, and a glTF
//! animation sampler of our own (the `gltf` crate's reader, our
//! interpolation and node hierarchy) to hold three.js's poses against.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use glam::{Mat4, Quat, Vec3};

/// One browser at a time: the first-frame timing and the real playing
/// must not share the two cores with another Chromium.
pub static BROWSER: Mutex<()> = Mutex::new(());

/// The repository's folder.
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Checks that the browser tools are there, with what to do when they are
/// not: the test fails, never skips.
fn check_tools() {
    let dir = std::env::var_os("DANCE2GLTF_PLAYWRIGHT_DIR").map(PathBuf::from);
    let ok = dir
        .as_ref()
        .is_some_and(|d| d.join("node_modules/playwright-core/package.json").is_file());
    assert!(
        ok,
        "playwright-core not found: run tests/setup/chromium.sh and export the \
         DANCE2GLTF_CHROMIUM and DANCE2GLTF_PLAYWRIGHT_DIR lines it prints"
    );
    let chromium = std::env::var("DANCE2GLTF_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    assert!(
        Path::new(&chromium).is_file(),
        "Chromium not found at {chromium}: run tests/setup/chromium.sh"
    );
}

/// Runs a plan (see tests/browser/check.mjs) and returns the browser's
/// report.
pub fn run_plan(dir: &Path, plan: serde_json::Value) -> serde_json::Value {
    check_tools();
    let mut plan = plan;
    plan["vendor"] = repo().join("assets/web/vendor.min.js").display().to_string().into();
    let path = dir.join("plan.json");
    std::fs::write(&path, serde_json::to_vec_pretty(&plan).unwrap()).unwrap();
    let _one = BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let out = Command::new("node")
        .arg(repo().join("tests/browser/check.mjs"))
        .arg(&path)
        .output()
        .unwrap_or_else(|e| panic!("cannot run node (is it installed?): {e}"));
    assert!(
        out.status.success(),
        "the browser checks failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the browser's report is not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Asserts that a page or load logged no error and no warning, requested
/// nothing from outside itself, had no failed request and raised no dialog.
pub fn assert_quiet(what: &str, log: &serde_json::Value) {
    let console: Vec<&serde_json::Value> = log["console"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["type"] == "error" || m["type"] == "warning")
        .collect();
    assert!(console.is_empty(), "{what}: the console said {console:#?}");
    for key in ["errors", "requests", "failed", "dialogs"] {
        if let Some(list) = log[key].as_array() {
            assert!(list.is_empty(), "{what}: {key}: {list:#?}");
        }
    }
}

/// A bone's world position and rotation as the page reports them.
pub fn bone(bones: &serde_json::Value, name: &str) -> (Vec3, Quat) {
    let b = &bones[name];
    let f = |v: &serde_json::Value, i: usize| v[i].as_f64().unwrap() as f32;
    let p = &b["position"];
    let q = &b["rotation"];
    (
        Vec3::new(f(p, 0), f(p, 1), f(p, 2)),
        Quat::from_xyzw(f(q, 0), f(q, 1), f(q, 2), f(q, 3)),
    )
}

/// A glTF file's node hierarchy and one of its animations, sampled by our
/// own reading of the spec: LINEAR keys, slerp for rotations, local TRS
/// composed from the scene's roots.
pub struct Sampled {
    /// The nodes' names.
    pub names: Vec<String>,
    parents: Vec<Option<usize>>,
    rest: Vec<(Vec3, Quat, Vec3)>,
    /// Per node: (times, values) of translation, rotation and scale.
    channels: Vec<[Option<(Vec<f32>, Vec<[f32; 4]>)>; 3]>,
    /// The animation's length, seconds.
    pub duration: f32,
    /// The animation's name.
    pub name: String,
    /// The nodes that are joints of a skin.
    pub joints: Vec<usize>,
}

impl Sampled {
    /// Reads `path` (a .glb) and its animation `index`.
    pub fn read(path: &Path, index: usize) -> Sampled {
        let doc = gltf::Gltf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let blob = doc.blob.clone().expect("a GLB with its BIN chunk");
        let buffers = [blob];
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
                let (t, r, s) = node.transform().decomposed();
                (Vec3::from_array(t), Quat::from_array(r), Vec3::from_array(s))
            })
            .collect();
        let names = doc.nodes().map(|n| n.name().unwrap_or("").to_string()).collect();
        let anim = doc.animations().nth(index).expect("the animation");
        let mut channels: Vec<[Option<(Vec<f32>, Vec<[f32; 4]>)>; 3]> = (0..n).map(|_| [None, None, None]).collect();
        let mut duration = 0.0f32;
        for ch in anim.channels() {
            assert_eq!(
                ch.sampler().interpolation(),
                gltf::animation::Interpolation::Linear,
                "this sampler reads LINEAR keys"
            );
            let reader = ch.reader(|b| Some(&buffers[b.index()][..]));
            let times: Vec<f32> = reader.read_inputs().unwrap().collect();
            duration = duration.max(times.last().copied().unwrap_or(0.0));
            let node = ch.target().node().index();
            use gltf::animation::util::ReadOutputs;
            let (slot, values): (usize, Vec<[f32; 4]>) = match reader.read_outputs().unwrap() {
                ReadOutputs::Translations(it) => (0, it.map(|v| [v[0], v[1], v[2], 0.0]).collect()),
                ReadOutputs::Rotations(it) => (1, it.into_f32().collect()),
                ReadOutputs::Scales(it) => (2, it.map(|v| [v[0], v[1], v[2], 0.0]).collect()),
                ReadOutputs::MorphTargetWeights(_) => continue,
            };
            channels[node][slot] = Some((times, values));
        }
        let joints = doc
            .skins()
            .flat_map(|s| s.joints().map(|j| j.index()).collect::<Vec<_>>())
            .collect();
        Sampled {
            names,
            parents,
            rest,
            channels,
            duration,
            name: anim.name().unwrap_or("").to_string(),
            joints,
        }
    }

    /// Every node's world transform at animation time `t` (clamped to the
    /// keys), by node index.
    pub fn world(&self, t: f32) -> Vec<Mat4> {
        let n = self.names.len();
        let mut world: Vec<Option<Mat4>> = vec![None; n];
        fn key(times: &[f32], t: f32) -> (usize, usize, f32) {
            if t <= times[0] {
                return (0, 0, 0.0);
            }
            let last = times.len() - 1;
            if t >= times[last] {
                return (last, last, 0.0);
            }
            let i = times.partition_point(|&x| x <= t) - 1;
            (i, i + 1, (t - times[i]) / (times[i + 1] - times[i]))
        }
        let local = |i: usize| -> Mat4 {
            let (mut tr, mut rot, mut sc) = self.rest[i];
            for (slot, channel) in self.channels[i].iter().enumerate() {
                let Some((times, values)) = channel else { continue };
                let (a, b, u) = key(times, t);
                let (va, vb) = (values[a], values[b]);
                match slot {
                    1 => rot = Quat::from_array(va).slerp(Quat::from_array(vb), u),
                    _ => {
                        let v = Vec3::new(va[0], va[1], va[2]).lerp(Vec3::new(vb[0], vb[1], vb[2]), u);
                        if slot == 0 {
                            tr = v;
                        } else {
                            sc = v;
                        }
                    }
                }
            }
            Mat4::from_scale_rotation_translation(sc, rot, tr)
        };
        fn resolve(i: usize, parents: &[Option<usize>], world: &mut [Option<Mat4>], local: &dyn Fn(usize) -> Mat4) -> Mat4 {
            if let Some(m) = world[i] {
                return m;
            }
            let m = match parents[i] {
                Some(p) => resolve(p, parents, world, local) * local(i),
                None => local(i),
            };
            world[i] = Some(m);
            m
        }
        (0..n)
            .map(|i| resolve(i, &self.parents, &mut world, &local))
            .collect()
    }
}

/// A PNG's pixels as RGBA, with its width and height.
pub fn read_png(path: &Path) -> (Vec<u8>, u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf.chunks(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
        other => panic!("{}: unexpected PNG colour type {other:?}", path.display()),
    };
    (rgba, info.width, info.height)
}
