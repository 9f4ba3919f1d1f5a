//! Prints the validation report (Eq. 10 per frame, joint speed) of model
//! files on the dataset's validation songs, as docs/training.md's table was
//! made: `cargo run --release --example validate_models -- MODEL.d2g...`
//! (dataset from `$DANCE2GLTF_DATA`, else ../shared/dataset).

use std::path::Path;

use dance2gltf::model::ModelFile;
use dance2gltf::model::dataset_song::DatasetSong;
use dance2gltf::model::eval::validate;
use dance2gltf::motion::split::VALIDATION;
use dance2gltf::motion::{dataset_dir, load_sequence};

fn main() -> anyhow::Result<()> {
    let dir = dataset_dir(None);
    let sequences = VALIDATION
        .iter()
        .map(|name| load_sequence(&dir, name))
        .collect::<Result<Vec<_>, _>>()?;
    for path in std::env::args().skip(1) {
        let model = ModelFile::load(Path::new(&path))?;
        // Each song with the style's one-hot position in this model; songs
        // of styles it does not dance are left out.
        let songs = sequences
            .iter()
            .filter_map(|seq| Some((seq, model.header.slot(seq.style)?)))
            .map(|(seq, slot)| DatasetSong::prepare(seq, slot))
            .collect::<Result<Vec<_>, _>>()?;
        let report = validate(&model.network, &model.header, &songs, 0);
        println!(
            "{path}: {} at step {} (seed 0)\n{}",
            model.header.config.variant.name(),
            model.header.steps,
            report.table()
        );
    }
    Ok(())
}
