//! What each build links: the library and the Python module without the
//! command line's crates or the evaluation's plotting (plotters, png and the
//! font rasteriser only `dance2gltf eval` draws with), and no build but
//! training with burn (read from `cargo tree`, the resolved dependency graph
//! of Cargo.lock). The font file itself is compiled only into the
//! evaluation module, which the `eval` feature gates.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// `cargo tree` of `edges` (such as `normal`), one line per crate in
/// `format`, for the given feature arguments.
fn cargo_tree(edges: &str, format: &str, features: &[&str]) -> String {
    let output = Command::new(env!("CARGO"))
        .args([
            "tree", "--locked", "-e", edges, "--prefix", "none", "--format", format,
        ])
        .args(features)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        output.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// The crate names in the normal (non-dev, non-build) dependency tree of the
/// given feature arguments.
fn tree(features: &[&str]) -> Vec<String> {
    cargo_tree("normal", "{p}", features)
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(str::to_string)
        .collect()
}

fn has(crates: &[String], name: &str) -> bool {
    crates.iter().any(|c| c == name)
}

#[test]
fn the_python_module_links_no_command_line_crate_and_no_burn() {
    let crates = tree(&["--no-default-features", "--features", "python"]);
    assert!(has(&crates, "pyo3"), "{crates:?}");
    for name in [
        "clap",
        "indicatif",
        "anyhow",
        "burn",
        "plotters",
        "plotters-bitmap",
        "png",
        "ab_glyph",
        "ab_glyph_rasterizer",
        "owned_ttf_parser",
        "ttf-parser",
    ] {
        assert!(!has(&crates, name), "{name} in the python build");
    }
}

#[test]
fn the_command_line_draws_the_evaluation_plots() {
    let crates = tree(&[]);
    for name in ["plotters", "png", "ab_glyph"] {
        assert!(has(&crates, name), "{name} missing from the default build");
    }
    let library = tree(&["--no-default-features"]);
    assert!(!has(&library, "plotters"), "plotters in the bare library");
}

#[test]
fn the_default_build_has_the_command_line_but_not_burn() {
    let crates = tree(&[]);
    for name in ["clap", "indicatif", "anyhow"] {
        assert!(has(&crates, name), "{name} missing from the default build");
    }
    assert!(!has(&crates, "burn"), "burn in the default build");
}

#[test]
fn training_builds_on_burn() {
    assert!(has(&tree(&["--features", "train"]), "burn"));
}

/// Each crate of the tree (`name vX.Y.Z`) with the feature lists it is
/// built with (one for the target and one for build scripts and proc macros
/// where the two differ): normal and build dependencies, and
/// dev-dependencies too when `dev` is set.
fn features(args: &[&str], dev: bool) -> BTreeMap<String, BTreeSet<String>> {
    let edges = if dev {
        "normal,build,dev"
    } else {
        "normal,build"
    };
    let text = cargo_tree(edges, "{p}|{f}", args);
    let mut crates: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in text.lines() {
        let Some((package, features)) = line.split_once('|') else {
            continue;
        };
        // "name v1.2.3 (proc-macro)", and " (*)" after a repeat's features.
        let mut words = package.split_whitespace();
        let (Some(name), Some(version)) = (words.next(), words.next()) else {
            continue;
        };
        crates
            .entry(format!("{name} {version}"))
            .or_default()
            .insert(features.trim_end_matches(" (*)").to_string());
    }
    crates
}

/// tests/run.sh builds the command line's release, then the tests with
/// `train`, in one target folder. Where a crate both builds share is built
/// with other features in one, cargo compiles it again, and every crate
/// above it: so each feature `train` turns on in a shared crate is turned on
/// in Cargo.toml for all builds.
#[test]
fn the_tests_build_shares_every_crate_with_the_command_line() {
    let release = features(&[], false);
    let tests = features(&["--features", "train"], true);
    let differ: Vec<String> = release
        .iter()
        // The crate itself differs by `train`, and is compiled for each.
        .filter(|(name, _)| !name.starts_with("dance2gltf "))
        .filter_map(|(name, built)| {
            let other = tests.get(name)?;
            (other != built)
                .then(|| format!("{name}: {built:?} in the release, {other:?} in the tests"))
        })
        .collect();
    assert!(
        differ.is_empty(),
        "crates built with other features for the tests (add the features to Cargo.toml's shared list):\n{}",
        differ.join("\n")
    );
}
