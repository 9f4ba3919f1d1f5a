//! Deflates the web page's vendored bundle (`assets/web/vendor.min.js`,
//! three.js and three-vrm minified) into the build's output folder: the
//! binary and the Python module carry it at a quarter of its size, and
//! `export::html` inflates it when it writes a page.

use std::io::Write;
use std::path::PathBuf;

const BUNDLE: &str = "assets/web/vendor.min.js";

fn main() {
    println!("cargo::rerun-if-changed={BUNDLE}");
    let bytes = std::fs::read(BUNDLE).unwrap_or_else(|e| panic!("cannot read {BUNDLE}: {e}"));
    let mut encoder = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(&bytes).expect("deflating into memory");
    let deflated = encoder.finish().expect("deflating into memory");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("vendor.min.js.deflate"), deflated)
        .expect("writing into the build's output folder");
}
