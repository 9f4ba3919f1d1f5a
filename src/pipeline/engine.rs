//! Which engine makes the dance.

/// How a song's dance is made.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::EnumIter,
    strum::Display,
)]
#[strum(serialize_all = "kebab-case", ascii_case_insensitive)]
pub enum Engine {
    /// Bars of the captured training dances composed to the song's bars,
    /// chosen to follow the model's dance and the music
    /// ([`crate::choreo`]): the dance keeps time with the bar, and its
    /// motion is captured motion.
    #[default]
    Choreo,
    /// The LSTM-autoencoder's own dance, frame by frame
    /// ([`crate::model::Dancer`]).
    Model,
}

impl Engine {
    /// The engine's name: `choreo` or `model`.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// What the engine does, in a line (for menus).
    pub fn description(self) -> &'static str {
        match self {
            Engine::Choreo => {
                "Bars of captured dances composed to the song's bars, guided by the model"
            }
            Engine::Model => "The LSTM-autoencoder's own dance, frame by frame",
        }
    }

    /// Every engine's name, for messages.
    pub fn names() -> Vec<&'static str> {
        use strum::IntoEnumIterator;
        Engine::iter().map(Engine::name).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engines_go_by_their_names() {
        assert_eq!("model".parse::<Engine>().unwrap(), Engine::Model);
        assert_eq!("Choreo".parse::<Engine>().unwrap(), Engine::Choreo);
        assert!("dance".parse::<Engine>().is_err());
        assert_eq!(Engine::Choreo.name(), "choreo");
        assert_eq!(Engine::names(), ["choreo", "model"]);
        assert_eq!(Engine::default(), Engine::Choreo);
    }
}
