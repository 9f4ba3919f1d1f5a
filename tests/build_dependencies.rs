//! What each build links: the library and the Python module without the
//! command line's crates or the evaluation's plotting (plotters, png and the
//! font rasteriser only `dance2gltf eval` draws with), and no build but
//! training with burn (read from `cargo tree`, the resolved dependency graph
//! of Cargo.lock). The font file itself is compiled only into the
//! evaluation module, which the `eval` feature gates.

use std::process::Command;

/// The crate names in the normal (non-dev, non-build) dependency tree of the
/// given feature arguments.
fn tree(features: &[&str]) -> Vec<String> {
    let output = Command::new(env!("CARGO"))
        .args([
            "tree", "--locked", "-e", "normal", "--prefix", "none", "--format", "{p}",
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
    String::from_utf8_lossy(&output.stdout)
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
