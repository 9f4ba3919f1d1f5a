//! Helpers of the browser tests: running a plan of checks in headless
//! Chromium (tests/browser/check.mjs), reading its report, and reading
//! its screenshots.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use glam::{Quat, Vec3};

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
    let ok = dir.as_ref().is_some_and(|d| {
        d.join("node_modules/playwright-core/package.json")
            .is_file()
    });
    assert!(
        ok,
        "playwright-core not found: run tests/setup/chromium.sh and export the \
         DANCE2GLTF_CHROMIUM and DANCE2GLTF_PLAYWRIGHT_DIR lines it prints"
    );
    let chromium =
        std::env::var("DANCE2GLTF_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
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
    plan["vendor"] = repo()
        .join("assets/web/vendor.min.js")
        .display()
        .to_string()
        .into();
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

/// A PNG's pixels as RGBA, with its width and height.
pub fn read_png(path: &Path) -> (Vec<u8>, u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        other => panic!("{}: unexpected PNG colour type {other:?}", path.display()),
    };
    (rgba, info.width, info.height)
}
