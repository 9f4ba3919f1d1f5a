//! The methods `dance2gltf eval` compares: both engines, and with
//! `--ablation` the choreography with one term of its cost off at a time and
//! a random walk on its transition graph, each with the sentence the report
//! describes it by.

use crate::choreo::{CostWeights, Library, Settings};

use super::evaluate::Method;

/// The full choreography's name among the methods: the default engine's
/// (`--engine choreo`).
pub const CHOREO: &str = "choreo";

/// The methods to evaluate with their descriptions: the model's own dance
/// and the full choreography, then, when `ablation`, the choreography
/// without the model term, without the music term, and a random walk.
pub fn methods(library: &Library, ablation: bool) -> Vec<(Method<'_>, String)> {
    let full = Settings::default();
    let mut methods = vec![
        (
            Method::model(),
            "the LSTM-autoencoder's own dance (`--engine model`)".to_string(),
        ),
        (
            Method::choreo(CHOREO, library, full),
            "bars of the training dances composed by the full cost (`--engine choreo`)".into(),
        ),
    ];
    if !ablation {
        return methods;
    }
    let with = |change: fn(&mut CostWeights)| {
        let mut settings = full;
        change(&mut settings.weights);
        settings
    };
    methods.extend([
        (
            Method::choreo("no model", library, with(|w| w.model = 0.0)),
            "the choreography without the LSTM-autoencoder term".to_string(),
        ),
        (
            Method::choreo("no music", library, with(|w| w.music = 0.0)),
            "the choreography without the music term".into(),
        ),
        (
            Method::choreo("random walk", library, with(random_walk)),
            "a random walk on the same transition graph (every cost term off, the seed's \
             noise alone)"
                .into(),
        ),
    ]);
    methods
}

/// Every cost term off, the seed's noise alone.
fn random_walk(w: &mut CostWeights) {
    *w = CostWeights {
        model: 0.0,
        music: 0.0,
        feet: 0.0,
        rhythm: 0.0,
        stretch: 0.0,
        transition: 0.0,
        reuse: 0.0,
        run: 0.0,
        noise: 1.0,
    };
}
