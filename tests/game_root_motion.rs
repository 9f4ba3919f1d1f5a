//! Root motion for games (`--root-motion`): with `root`, a `Root` node at
//! the floor carries the travel and the heading, the hips' offset from it
//! is the dance's sway, and every bone is where it is with `hips`; with
//! `in-place` the dance stays on the spot with the feet where they were
//! against the hips. Both pass the Khronos validator, and a file that
//! cannot hold a root (BVH) is refused before anything is written.

mod common;

use std::path::{Path, PathBuf};

use common::{ReadGltf, read_gltf};
use glam::Vec3;

fn demo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo.ogg")
}

/// Dances the demo with `args` into `dir/name`; the file read back.
fn dance(dir: &Path, name: &str, args: &[&str]) -> ReadGltf {
    dance_song(&demo(), dir, name, args)
}

fn dance_song(song: &Path, dir: &Path, name: &str, args: &[&str]) -> ReadGltf {
    let mut all = vec![song.to_str().unwrap(), "-q", "-o", name];
    all.extend_from_slice(args);
    let (code, _, stderr) = common::run_cli(dir, &all);
    assert_eq!(code, 0, "{stderr}");
    read_gltf(&dir.join(name))
}

fn node(read: &ReadGltf, name: &str) -> usize {
    read.names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no node {name} in {:?}", read.names))
}

/// Every node's world position at every key, by name.
fn worlds(read: &ReadGltf, names: &[&str]) -> Vec<Vec<Vec3>> {
    let nodes: Vec<usize> = names.iter().map(|n| node(read, n)).collect();
    (0..read.times.len())
        .map(|k| {
            let at = read.world_positions(k);
            nodes.iter().map(|&i| at[i]).collect()
        })
        .collect()
}

/// The names of the armature's bones (every node under the hips, and the
/// hips).
fn bones(read: &ReadGltf) -> Vec<String> {
    let hips = node(read, "Hips");
    (0..read.names.len())
        .filter(|&i| {
            let mut at = Some(i);
            while let Some(j) = at {
                if j == hips {
                    return true;
                }
                at = read.parents[j];
            }
            false
        })
        .map(|i| read.names[i].clone())
        .collect()
}

fn horizontal(v: Vec3) -> Vec3 {
    v.with_y(0.0)
}

#[test]
fn a_root_bone_carries_the_travel_and_every_bone_stays_where_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let hips = dance(dir.path(), "hips.glb", &[]);
    let root = dance(dir.path(), "root.glb", &["--root-motion", "root"]);
    assert!(!hips.names.iter().any(|n| n == "Root"), "{:?}", hips.names);
    let r = node(&root, "Root");
    assert_eq!(root.parents[r], None, "the root is the top of the armature");
    assert_eq!(
        root.parents[node(&root, "Hips")],
        Some(r),
        "the hips hang from the root"
    );
    assert_eq!(hips.times, root.times);

    // Every bone's world position as with `hips`, within 1 mm.
    let names = bones(&hips);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    assert!(names.len() >= 22, "{names:?}");
    let (a, b) = (worlds(&hips, &names), worlds(&root, &names));
    let mut worst = 0.0f32;
    for (pa, pb) in a.iter().zip(&b) {
        for (x, y) in pa.iter().zip(pb) {
            worst = worst.max(x.distance(*y));
        }
    }
    assert!(
        worst < 1e-3,
        "a bone moved {worst} m against --root-motion hips"
    );

    // The root walks on the floor, along the hips' path: their horizontal
    // offset from it is the sway, on average near zero.
    let paths = worlds(&root, &["Root", "Hips"]);
    let mut offset = Vec3::ZERO;
    let (mut travel, mut sway) = (0.0f32, 0.0f32);
    for (k, at) in paths.iter().enumerate() {
        assert!(
            at[0].y.abs() < 1e-4,
            "the root leaves the floor at key {k}: {}",
            at[0]
        );
        let d = horizontal(at[1] - at[0]);
        offset += d;
        sway = sway.max(d.length());
        travel = travel.max(horizontal(at[0] - paths[0][0]).length());
    }
    let mean = offset / paths.len() as f32;
    eprintln!("the hips sit {mean} m off the root on average, {sway} m at most");
    assert!(
        mean.length() < 0.02,
        "the hips sit {mean} m off the root on average"
    );
    assert!(sway < 0.5, "the hips stray {sway} m from the root");
    assert!(
        travel > 0.1,
        "the root never travels ({travel} m): the travel stayed on the hips"
    );
    // Its heading turns with the dance's (it is animated, not at rest).
    let turns = root.rotations[r]
        .as_ref()
        .expect("the root's rotation is animated");
    let most = turns
        .iter()
        .map(|q| q.angle_between(turns[0]))
        .fold(0.0f32, f32::max);
    assert!(most > 0.05, "the root never turns ({most} rad)");

    let validator = common::validator_dir();
    for file in ["root.glb", "hips.glb"] {
        let report = common::validate(&validator, &dir.path().join(file));
        let issues = &report["issues"];
        assert_eq!(issues["numErrors"], 0, "{file}: {report}");
        assert_eq!(issues["numWarnings"], 0, "{file}: {report}");
    }
}

#[test]
fn in_place_stays_on_the_spot_with_the_feet_where_they_were_against_the_hips() {
    // The demo, and 30 s of a waltz and a rumba that travel.
    let excerpt = ["--start", "30", "--duration", "30"];
    let mut songs = vec![(demo(), &[][..])];
    for name in ["DANCE_W_1", "DANCE_R_2"] {
        songs.push((common::dataset_song(name), &excerpt[..]));
    }
    for (song, excerpt) in songs {
        in_place(&song, excerpt);
    }
}

fn in_place(song: &Path, excerpt: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let hips = dance_song(song, dir.path(), "hips.glb", excerpt);
    let mut args = excerpt.to_vec();
    args.extend(["--root-motion", "in-place"]);
    let still = dance_song(song, dir.path(), "still.glb", &args);
    assert!(!still.names.iter().any(|n| n == "Root"));

    let range = |read: &ReadGltf| {
        let path: Vec<Vec3> = worlds(read, &["Hips"])
            .into_iter()
            .map(|p| horizontal(p[0]))
            .collect();
        let (lo, hi) = path
            .iter()
            .fold((path[0], path[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        (hi - lo).max_element()
    };
    let (danced, kept) = (range(&hips), range(&still));
    eprintln!(
        "{}: the hips range over {danced:.3} m as danced, {kept:.3} m in place",
        song.display()
    );
    assert!(kept < 0.15, "in place, the hips range over {kept} m");
    assert!(
        danced > kept,
        "the dance travels {danced} m, in place {kept} m"
    );

    // The feet against the hips: each foot and toe in the hips' own frame
    // is where it was (the body is moved as one).
    let parts = [
        "Hips",
        "LeftFoot",
        "RightFoot",
        "LeftToeBase",
        "RightToeBase",
    ];
    let frames = |read: &ReadGltf| -> Vec<Vec<Vec3>> {
        let h = node(read, "Hips");
        (0..read.times.len())
            .map(|k| {
                let at = read.world_positions(k);
                let turn = world_rotation(read, h, k).inverse();
                parts[1..]
                    .iter()
                    .map(|p| turn * (at[node(read, p)] - at[h]))
                    .collect()
            })
            .collect()
    };
    let (a, b) = (frames(&hips), frames(&still));
    let mut worst = 0.0f32;
    for (fa, fb) in a.iter().zip(&b) {
        for (x, y) in fa.iter().zip(fb) {
            worst = worst.max(x.distance(*y));
        }
    }
    assert!(worst < 1e-3, "a foot moved {worst} m against the hips");

    let report = common::validate(&common::validator_dir(), &dir.path().join("still.glb"));
    assert_eq!(report["issues"]["numErrors"], 0, "{report}");
    assert_eq!(report["issues"]["numWarnings"], 0, "{report}");
}

/// Node `i`'s world rotation at key `k`.
fn world_rotation(read: &ReadGltf, i: usize, k: usize) -> glam::Quat {
    let own = read.rotations[i].as_ref().map_or(read.rest[i].r, |v| v[k]);
    match read.parents[i] {
        Some(p) => world_rotation(read, p, k) * own,
        None => own,
    }
}

#[test]
fn a_loop_with_its_root_closes_on_the_floor() {
    let dir = tempfile::tempdir().unwrap();
    let read = dance(
        dir.path(),
        "loop.glb",
        &["--loop", "4", "--root-motion", "root"],
    );
    let path = worlds(&read, &["Root"]);
    let (first, last) = (path[0][0], path[path.len() - 1][0]);
    // The loop's last key is its first again: the root ends where it began
    // (a game adds each round's travel itself, and a loop travels none).
    assert!(
        first.distance(last) < 0.01,
        "the root ends {} m from its start",
        first.distance(last)
    );
    let r = node(&read, "Root");
    let turns = read.rotations[r].as_ref().unwrap();
    let turned = turns[0].angle_between(turns[turns.len() - 1]).to_degrees();
    assert!(
        turned < 2.0,
        "the root ends turned {turned} deg from its start"
    );
    assert!(dir.path().join("loop.wav").is_file());
}

#[test]
fn a_bvh_cannot_hold_a_root_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let song = demo();
    for args in [
        vec![
            song.to_str().unwrap(),
            "-o",
            "x.bvh",
            "--root-motion",
            "root",
        ],
        vec![song.to_str().unwrap(), "--bvh", "--root-motion", "root"],
        vec![song.to_str().unwrap(), "--root-motion", "feet"],
    ] {
        let (code, _, stderr) = common::run_cli(dir.path(), &args);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        let listed: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(listed.is_empty(), "{args:?} wrote {listed:?}");
    }
}

#[test]
fn on_characters_the_root_bone_carries_the_travel_or_the_dance_stays_in_place() {
    use dance2gltf::character;
    use dance2gltf::pipeline::{Options, Session};
    use dance2gltf::retarget::travel::Travel;

    let dir = tempfile::tempdir().unwrap();
    let rigs = common::rigs::rigs_dir();
    let mut session = Session::new();
    let dance = |session: &mut Session, travel| {
        let options = Options {
            travel,
            clip_name: Some("dance".into()),
            ..Options::default()
        };
        session.dance(&demo(), &options, &mut |_| {}).unwrap()
    };
    let dances: Vec<_> = [Travel::Hips, Travel::Root, Travel::InPlace]
        .into_iter()
        .map(|t| (t, dance(&mut session, t)))
        .collect();
    let validator = common::validator_dir();
    for rig in ["RobotExpressive.glb", "godot-platformer-robot.glb"] {
        let c = character::load(&rigs.join(rig)).unwrap();
        let hips_node = c.humanoid.bones[dance2gltf::skeleton::Bone::Hips.index()].unwrap();
        let mut worlds = Vec::new();
        for (travel, d) in &dances {
            let out = dir.path().join(format!("{travel}-{rig}"));
            dance2gltf::export::write_files(&d.render_on(&c, &out).unwrap()).unwrap();
            let report = common::validate(&validator, &out);
            let before = common::validate(&validator, &rigs.join(rig));
            for count in ["numErrors", "numWarnings"] {
                assert!(
                    report["issues"][count].as_u64() <= before["issues"][count].as_u64(),
                    "{rig} {travel}: {report}"
                );
            }
            worlds.push(common::rigs::posed(&out, "dance"));
        }
        let at = |m: &glam::Mat4| m.w_axis.truncate();
        // With a root bone: a joint above the hips moves against `hips`,
        // along the floor, and what hangs from it and is not the body (IK
        // targets) with it; every bone of the body stays within 1 mm.
        let (hips, root, still) = (&worlds[0], &worlds[1], &worlds[2]);
        let nodes = hips[0].len();
        let moved: Vec<usize> = (0..nodes)
            .filter(|&n| {
                hips.iter()
                    .zip(root)
                    .any(|(a, b)| at(&a[n]).distance(at(&b[n])) > 1e-3)
            })
            .collect();
        let r = *moved
            .iter()
            .find(|&&n| !moved.iter().any(|&m| m != n && c.rig.is_ancestor(m, n)))
            .unwrap_or_else(|| panic!("{rig}: no root moved"));
        for &n in &moved {
            assert!(
                c.rig.is_ancestor(r, n),
                "{rig}: node {n}, beside the root {r}, moved"
            );
            assert!(
                !c.humanoid.bones.contains(&Some(n)),
                "{rig}: the body's node {n} moved"
            );
        }
        assert!(c.rig.joints.contains(&r), "{rig}: node {r} is no joint");
        assert!(
            c.rig.is_ancestor(r, hips_node) && r != hips_node,
            "{rig}: node {r} is not above the hips"
        );
        let up = c.humanoid.axes.y_axis;
        let floor = |v: Vec3| v - up * v.dot(up);
        // The hips against the root, in the root's frame, less where they
        // are at rest: the sway, as a share of the character's height,
        // under 2 cm on a dancer of 1.8 m.
        let rest_world = c.rig.world[r];
        let rest_at = rest_world
            .inverse()
            .transform_point3(c.rig.position(hips_node));
        let (mut offset, mut travelled) = (Vec3::ZERO, 0.0f32);
        for frame in root {
            let against = frame[r].inverse().transform_point3(at(&frame[hips_node])) - rest_at;
            offset += floor(rest_world.transform_vector3(against));
            travelled = travelled.max(floor(at(&frame[r]) - at(&root[0][r])).length());
        }
        let mean = (offset / root.len() as f32).length() / c.humanoid.height;
        assert!(
            mean < 0.02 / 1.8,
            "{rig}: the hips sit {mean} heights off the root on average"
        );
        assert!(travelled > 0.01, "{rig}: the root never travels");
        // In place: the hips range over less than 15 cm on a dancer of
        // 1.8 m, and the feet are where they were against the hips.
        let path: Vec<Vec3> = still.iter().map(|f| floor(at(&f[hips_node]))).collect();
        let range = path
            .iter()
            .map(|p| p.distance(path[0]))
            .fold(0.0f32, f32::max)
            / c.humanoid.height;
        assert!(
            range < 0.15 / 1.8,
            "{rig}: in place, the hips range over {range} heights"
        );
        for side in [
            dance2gltf::skeleton::Bone::LeftFoot,
            dance2gltf::skeleton::Bone::RightFoot,
        ] {
            let foot = c.humanoid.bones[side.index()].unwrap();
            let worst = hips
                .iter()
                .zip(still)
                .map(|(a, b)| {
                    let against =
                        |f: &[glam::Mat4]| f[hips_node].inverse().transform_point3(at(&f[foot]));
                    against(a).distance(against(b))
                })
                .fold(0.0f32, f32::max);
            assert!(
                worst < 1e-3,
                "{rig}: the {side:?} moved {worst} against the hips in place"
            );
        }
        println!(
            "{rig}: root node {r}, hips off it {mean:.4} heights on average, in place they range {range:.4} heights"
        );
    }
    // Our mannequin's skeleton begins at its hips: no root to carry the
    // travel, which is said, and nothing written.
    let mannequin = dir.path().join("mannequin.glb");
    common::rigs::write_mannequin(&mannequin);
    let c = character::load(&mannequin).unwrap();
    let out = dir.path().join("danced-mannequin.glb");
    let error = dances[1].1.render_on(&c, &out).unwrap_err().to_string();
    assert!(error.contains("no root bone above its hips"), "{error}");
    assert!(!out.exists());
}
