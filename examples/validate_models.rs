//! Prints the validation report (Eq. 10 per frame, joint speed) of model
//! files on the dataset's validation songs, as docs/training.md's table was
//! made: `cargo run --release --example validate_models -- MODEL.d2g...`
//! (dataset from `$DANCE2GLTF_DATA`, else ../shared/dataset).

use std::path::Path;

use dance2gltf::model::ModelFile;
use dance2gltf::model::eval::{DatasetSong, validate};
use dance2gltf::motion::split::VALIDATION;
use dance2gltf::motion::{dataset_dir, load_sequence};

fn main() -> anyhow::Result<()> {
    let dir = dataset_dir(None);
    let songs = VALIDATION
        .iter()
        .map(|name| Ok(DatasetSong::prepare(&load_sequence(&dir, name)?)?))
        .collect::<anyhow::Result<Vec<_>>>()?;
    for path in std::env::args().skip(1) {
        let model = ModelFile::load(Path::new(&path))?;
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
