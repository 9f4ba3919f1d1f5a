//! `--style auto` on the dataset's songs: how often the style picked from
//! the tempo and metre is the style the song was danced to.

use dance2gltf::features::analyze_file;
use dance2gltf::motion::{self, Style};
use dance2gltf::pipeline::style::choose;

#[test]
fn auto_style_matches_the_dataset_for_most_songs() {
    let dir = motion::dataset_dir(None);
    let names = motion::dataset::sequence_names(&dir).unwrap_or_else(|e| {
        panic!("the dataset is needed (set DANCE2GLTF_DATA): {e}");
    });
    assert_eq!(names.len(), 40);
    // confusion[real][picked]
    let mut confusion = [[0usize; 4]; 4];
    let index = |s: Style| Style::DATASET.iter().position(|&a| a == s).unwrap();
    for name in &names {
        let seq = motion::load_sequence(&dir, name).unwrap();
        let (_, analysis) = analyze_file(&seq.audio).unwrap();
        let choice = choose(&analysis);
        println!("{name:12} {}", choice.reason);
        confusion[index(seq.style)][index(choice.style)] += 1;
    }
    println!("real \\ picked  waltz  tango  cha-cha  rumba");
    for (real, row) in Style::DATASET.iter().zip(&confusion) {
        println!(
            "{:13} {:6} {:6} {:8} {:6}",
            real.name(),
            row[0],
            row[1],
            row[2],
            row[3]
        );
    }
    let right: usize = (0..4).map(|i| confusion[i][i]).sum();
    println!("right: {right} of {}", names.len());
    // Waltzes must be told from the rest by their metre.
    let waltz = confusion[index(Style::WALTZ)];
    assert!(waltz[0] >= 22, "waltzes found: {waltz:?}");
    let others_as_waltz: usize = (1..4).map(|i| confusion[i][0]).sum();
    assert!(
        others_as_waltz <= 2,
        "duple songs taken for waltzes: {others_as_waltz}"
    );
    assert!(right >= 30, "{right} of 40 right");
}
