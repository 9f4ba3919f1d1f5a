//! The optional sidecar `<stem>.json` beside a capture:
//! `{"style": "foxtrot", "offset": 1.5, "beats_per_bar": 4}`.
//!
//! - `style`: the dance's style, a [`Style`] name (lowercase letters,
//!   digits and `-`, starting with a letter, at most 32);
//! - `offset`: seconds into the song at which the capture's first frame
//!   falls (default 0, never negative);
//! - `beats_per_bar`: beats in a bar of the song (2 to 12; default
//!   [`Style::default_beats_per_bar`]: 3 for a waltz, else 4).
//!
//! Any other field is an error that names it.

use std::path::Path;

use serde::Deserialize;

use super::error::CaptureError;
use crate::motion::Style;
use crate::motion::dataset::BEATS_PER_BAR;

/// The sidecar's fields.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// The style.
    pub style: Option<Style>,
    /// Seconds into the song of the first frame.
    pub offset: Option<f64>,
    /// Beats in a bar.
    pub beats_per_bar: Option<u32>,
}

/// Reads and checks the sidecar at `path`; `None` when there is none.
pub fn read(path: &Path) -> Result<Option<Sidecar>, CaptureError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(CaptureError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let bad = |message: String| CaptureError::Sidecar {
        path: path.to_path_buf(),
        message,
    };
    let de = &mut serde_json::Deserializer::from_str(&text);
    let sidecar: Sidecar = serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner().to_string();
        if field == "." {
            bad(inner)
        } else {
            bad(format!("field `{field}`: {inner}"))
        }
    })?;
    if let Some(offset) = sidecar.offset
        && !(offset.is_finite() && offset >= 0.0)
    {
        return Err(bad(format!(
            "field `offset`: {offset} is not a time in the song (0 or more seconds)"
        )));
    }
    if let Some(beats) = sidecar.beats_per_bar
        && !BEATS_PER_BAR.contains(&(beats as usize))
    {
        return Err(bad(format!(
            "field `beats_per_bar`: {beats} is not {} to {} beats",
            BEATS_PER_BAR.start(),
            BEATS_PER_BAR.end()
        )));
    }
    Ok(Some(sidecar))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_str(text: &str) -> Result<Option<Sidecar>, CaptureError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        std::fs::write(&path, text).unwrap();
        read(&path)
    }

    #[test]
    fn fields_and_errors() {
        let s = read_str(r#"{"style": "foxtrot", "offset": 1.5, "beats_per_bar": 4}"#)
            .unwrap()
            .unwrap();
        assert_eq!(s.style.map(Style::name), Some("foxtrot"));
        assert_eq!(s.offset, Some(1.5));
        let err = read_str(r#"{"style": "waltz", "tempo": 90}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown field `tempo`"), "{err}");
        let err = read_str(r#"{"style": "Fox Trot"}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("field `style`"), "{err}");
        let err = read_str(r#"{"offset": -1}"#).unwrap_err().to_string();
        assert!(err.contains("field `offset`"), "{err}");
        let err = read_str(r#"{"offset": "soon"}"#).unwrap_err().to_string();
        assert!(err.contains("field `offset`"), "{err}");
        let err = read_str(r#"{"beats_per_bar": 1}"#).unwrap_err().to_string();
        assert!(err.contains("field `beats_per_bar`"), "{err}");
        assert!(read(Path::new("/nonexistent/x.json")).unwrap().is_none());
    }
}
