//! Characters for Python: a dance put on a character file
//! (`Dance.save_on`), and on a rig described bone by bone
//! (`Dance.retarget_rig`), which is how the Blender add-on hands the core
//! an armature it has in its scene, so that Blender and the command line
//! retarget with one code.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::arrays::array2;
use super::errors::from_export;
use crate::character::rig::{Bounds, RigNode, Trs};
use crate::character::{CharacterError, CharacterErrorKind, Rig, humanoid};
use crate::pipeline::Dance;
use crate::retarget::onto::NodeClip;
use crate::skeleton::{Bone, Preset};

/// A character file that cannot be used as the Python exception it stands
/// for.
pub fn from_character(e: CharacterError) -> PyErr {
    let message = e.to_string();
    match &e.kind {
        CharacterErrorKind::Io(io) if io.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        CharacterErrorKind::Io(_) => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// Reads a character and renders `dance` on it for `path` (never over the
/// character: [`Dance::render_on`] refuses).
pub fn render_on(
    dance: &Dance,
    character: &Path,
    path: &Path,
) -> PyResult<Vec<crate::export::File>> {
    let character = crate::character::load(character).map_err(from_character)?;
    dance.render_on(&character, path).map_err(from_export)
}

/// A bone's mesh box as Python passes it: its lowest and highest corner,
/// or None for a bone that moves no mesh.
pub type BoneBox = Option<([f32; 3], [f32; 3])>;

/// A rig from its bones' names, parents (indices, parents before or after
/// children) and rest matrices in one space (an armature's), with each
/// bone's mesh box in that space where it has one.
pub fn rig_of(
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    rest: Vec<[[f32; 4]; 4]>,
    bounds: Option<Vec<BoneBox>>,
) -> PyResult<Rig> {
    let n = names.len();
    if parents.len() != n || rest.len() != n {
        return Err(PyValueError::new_err(format!(
            "{n} names, {} parents and {} rest matrices: one of each a bone",
            parents.len(),
            rest.len()
        )));
    }
    // Rest matrices are rows (as Blender's and numpy's print them).
    let world: Vec<Mat4> = rest
        .iter()
        .map(|rows| Mat4::from_cols_array_2d(rows).transpose())
        .collect();
    if let Some(p) = parents.iter().flatten().find(|&&p| p >= n) {
        return Err(PyValueError::new_err(format!(
            "a parent is {p}, but there are {n} bones"
        )));
    }
    let nodes: Vec<RigNode> = names
        .into_iter()
        .zip(&parents)
        .enumerate()
        .map(|(i, (name, &parent))| {
            let local = match parent {
                Some(p) => world[p].inverse() * world[i],
                None => world[i],
            };
            let (scale, rotation, translation) = local.to_scale_rotation_translation();
            RigNode {
                name,
                parent,
                rest: Trs {
                    translation,
                    rotation: rotation.normalize(),
                    scale,
                },
            }
        })
        .collect();
    let mut rig =
        Rig::new(nodes, (0..n).collect()).map_err(|e| PyValueError::new_err(e.to_string()))?;
    if let Some(bounds) = bounds {
        if bounds.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} mesh boxes for {n} bones",
                bounds.len()
            )));
        }
        rig.bounds = bounds
            .into_iter()
            .map(|b| b.map(|(lo, hi)| -> Bounds { (Vec3::from(lo), Vec3::from(hi)) }))
            .collect();
    }
    Ok(rig)
}

/// What `Dance.retarget_rig` returns: the mapping and the keys, by bone
/// name.
pub fn keys<'py>(
    py: Python<'py>,
    rig: &Rig,
    humanoid: &humanoid::Humanoid,
    clip: &NodeClip,
) -> PyResult<Bound<'py, PyDict>> {
    let name = |node: usize| rig.nodes[node].name.clone();
    let mut mapping = BTreeMap::new();
    let mut missing = Vec::new();
    for bone in Bone::ALL {
        match humanoid.bones[bone.index()] {
            Some(node) => {
                mapping.insert(bone.name(), name(node));
            }
            None => missing.push(bone.name()),
        }
    }
    let rotations = PyDict::new(py);
    for (node, keys) in &clip.rotations {
        let flat: Vec<f32> = keys.iter().flat_map(|q| q.to_array()).collect();
        rotations.set_item(name(*node), array2(py, (keys.len(), 4), flat)?)?;
    }
    let translations = PyDict::new(py);
    for (node, keys) in &clip.translations {
        let flat: Vec<f32> = keys.iter().flat_map(|t| t.to_array()).collect();
        translations.set_item(name(*node), array2(py, (keys.len(), 3), flat)?)?;
    }
    let out = PyDict::new(py);
    out.set_item("mapping", mapping)?;
    out.set_item("missing", missing)?;
    out.set_item("rotations", rotations)?;
    out.set_item("translations", translations)?;
    out.set_item("fps", clip.fps)?;
    out.set_item("frames", clip.frames)?;
    out.set_item("leg_ratio", clip.leg_ratio)?;
    Ok(out)
}

/// Puts `dance` on `rig`: finds its humanoid (by `preset`'s names alone
/// when given), retargets with the dance's contacts.
pub fn retarget(
    dance: &Dance,
    rig: &Rig,
    preset: Option<Preset>,
) -> PyResult<(humanoid::Humanoid, NodeClip)> {
    let found = match preset {
        Some(p) => humanoid::find_named(rig, p),
        None => humanoid::find(rig, None),
    };
    let humanoid = found
        .map_err(|why| PyValueError::new_err(format!("the skeleton is not a humanoid: {why}")))?;
    let clip = dance.onto(rig, &humanoid).ok_or_else(|| {
        PyValueError::new_err(
            "the rig has no root bone above its hips to carry the travel \
             (use root_motion=\"hips\" or \"in-place\")",
        )
    })?;
    Ok((humanoid, clip))
}
