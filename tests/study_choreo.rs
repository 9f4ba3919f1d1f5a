//! The choreography's data on the dataset: the unit library the binary
//! carries (built from the training split only, compact, and rebuilt byte
//! for byte by `dance2gltf build-library`), and the tango, which has one
//! capture.

mod common;

use assert_cmd::Command;
use dance2gltf::audio::synth::Tune;
use dance2gltf::choreo::graph::Graph;
use dance2gltf::choreo::{self, Library, Settings};
use dance2gltf::features::analyze_file;
use dance2gltf::hearing::count::count;
use dance2gltf::hearing::metre::metre;
use dance2gltf::model::Dancer;
use dance2gltf::motion::Style;
use dance2gltf::motion::split::VALIDATION;

#[test]
fn the_embedded_library_is_the_training_split_and_rebuilds_byte_for_byte() {
    let library = Library::embedded().unwrap();
    for source in &library.sources {
        assert!(
            !VALIDATION.contains(&source.name.as_str()),
            "{}",
            source.name
        );
    }
    for style in Style::DATASET {
        assert!(!library.of_style(style).is_empty(), "no {style} units");
    }
    let bytes = std::fs::read("assets/choreo/units.d2u").unwrap();
    assert!(bytes.len() <= 12_000_000, "{} bytes", bytes.len());
    // The shipped model is the one the library's code came from.
    let dancer = Dancer::embedded(Style::WALTZ).unwrap();
    library.check_model(dancer.model()).unwrap();

    let out = common::scratch("choreo-library").join("units.d2u");
    let output = Command::cargo_bin("dance2gltf")
        .unwrap()
        .env("DANCE2GLTF_DATA", common::dataset_dir())
        .args(["build-library", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("units from"), "{stdout}");
    assert!(
        std::fs::read(&out).unwrap() == bytes,
        "build-library does not rebuild assets/choreo/units.d2u"
    );
}

#[test]
fn the_tango_has_one_capture_and_repeats_itself_in_a_long_song() {
    let library = Library::embedded().unwrap();
    let tango = library.of_style(Style::TANGO);
    let sources: std::collections::BTreeSet<usize> =
        tango.iter().map(|&u| library.units[u].source).collect();
    assert_eq!(sources.len(), 1);
    let graph = Graph::for_style(library, Style::TANGO);
    eprintln!(
        "tango: {} units, {} in the transition graph (largest edge {} cm)",
        tango.len(),
        graph.len(),
        graph.max_cost
    );
    // A 3-minute song at a tango's 128 BPM: how often units come back.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tango.wav");
    let tune = Tune {
        bpm: 128.0,
        seconds: 180.0,
        ..Tune::default()
    };
    common::write_tune(&path, &tune, 1);
    let (_, analysis) = analyze_file(&path).unwrap();
    let dancer = Dancer::embedded(Style::TANGO).unwrap();
    let bars = count(&analysis, metre(&analysis), Some(Style::TANGO))
        .bars(&analysis, library.beats_per_bar(Style::TANGO));
    let c = choreo::for_song(library, &dancer, &analysis, &bars, 0, &Settings::default()).unwrap();
    let mut uses = std::collections::BTreeMap::new();
    for p in &c.placed {
        *uses.entry(p.unit).or_insert(0usize) += 1;
    }
    let again = c.placed.len() - uses.len();
    let most = uses.values().copied().max().unwrap_or(0);
    eprintln!(
        "3-minute tango: {} bars from {} distinct units ({again} bars repeat one, the most used {most} times); runs {:?}",
        c.placed.len(),
        uses.len(),
        c.runs()
    );
    assert!(
        c.placed.len() > graph.len(),
        "the song has more bars than the graph has units"
    );
    // Repeats, but spread over the graph rather than one unit looped.
    assert!(
        uses.len() * 2 >= graph.len(),
        "{} of {} units used",
        uses.len(),
        graph.len()
    );
    assert!(most <= c.placed.len() / 4, "one unit danced {most} times");
    assert!(c.runs().iter().all(|&r| r <= 8));
}
