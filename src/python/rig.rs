//! The skeleton vocabulary for Python: our bones, the bone-name presets and
//! the mapping of a rig's bone names onto ours ([`crate::skeleton::names`]),
//! so the Blender add-on maps rigs exactly as the core does.

use std::collections::BTreeMap;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::skeleton::names::{Preset, best_preset};
use crate::skeleton::{BONE_COUNT, Bone};

/// Registers `BONES`, `BONE_PRESETS` and `map_bones`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("BONES", Bone::ALL.map(Bone::name).to_vec())?;
    let presets: BTreeMap<&str, &str> = Preset::ALL
        .into_iter()
        .map(|p| (p.name(), p.description()))
        .collect();
    m.add("BONE_PRESETS", presets)?;
    m.add_function(wrap_pyfunction!(map_bones, m)?)
}

/// Maps a rig's bone names onto our bones with a preset (one of
/// `BONE_PRESETS`, any case, or `auto` for the one that maps the most):
/// returns `(preset, {our bone: their bone}, [our bones not mapped])`.
#[pyfunction]
#[pyo3(signature = (names, preset = "auto"))]
fn map_bones(
    names: Vec<String>,
    preset: &str,
) -> PyResult<(
    &'static str,
    BTreeMap<&'static str, String>,
    Vec<&'static str>,
)> {
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let (preset, found): (Preset, [Option<usize>; BONE_COUNT]) =
        if preset.eq_ignore_ascii_case("auto") {
            best_preset(&names)
        } else {
            let p = self::preset(preset)?;
            (p, p.map(&names))
        };
    let mut mapping = BTreeMap::new();
    let mut missing = Vec::new();
    for bone in Bone::ALL {
        match found[bone.index()] {
            Some(i) => {
                mapping.insert(bone.name(), names[i].to_string());
            }
            None => missing.push(bone.name()),
        }
    }
    Ok((preset.name(), mapping, missing))
}

/// The preset a name (any case) gives, or a ValueError listing them.
pub fn preset(name: &str) -> PyResult<Preset> {
    Preset::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Preset::ALL.map(Preset::name).to_vec();
        PyValueError::new_err(format!(
            "unknown bone-name preset {name:?}: auto or one of {}",
            known.join(", ")
        ))
    })
}
