//! A character's own file with a dance added: its glTF JSON kept as it was
//! (meshes, materials, textures, morph targets, skins, other animations,
//! extensions such as VRM's), its buffers and the image files it named
//! gathered into the binary chunk, and one more animation whose samplers,
//! accessors and buffer view are appended.

use glam::{Quat, Vec3};
use serde_json::{Value, json};

use super::ExportError;
use crate::character::container::Document;
use crate::retarget::onto::NodeClip;

/// The GLB chunk types.
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Pads `bytes` to a multiple of `align` with `fill`.
fn pad(bytes: &mut Vec<u8>, align: usize, fill: u8) {
    while !bytes.len().is_multiple_of(align) {
        bytes.push(fill);
    }
}

/// The character's document with `clip` added as an animation named
/// `name` (its extras carrying `plan`, when there is one), as binary glTF
/// (a `.glb`, or a `.vrm` for a VRM character).
pub fn glb(
    doc: &Document,
    clip: &NodeClip,
    name: &str,
    plan: Option<&Value>,
) -> Result<Vec<u8>, ExportError> {
    if clip.frames == 0 {
        return Err(ExportError::Empty);
    }
    if !(clip.fps.is_finite() && clip.fps > 0.0) {
        return Err(ExportError::FrameRate(clip.fps));
    }
    let mut json = doc.json.clone();
    // Every buffer into one binary chunk, each starting 16-byte aligned so
    // that the views keep their alignment.
    let mut bin: Vec<u8> = Vec::new();
    let mut starts = Vec::with_capacity(doc.buffers.len());
    for data in &doc.buffers {
        pad(&mut bin, 16, 0);
        starts.push(bin.len() as u64);
        bin.extend_from_slice(data);
    }
    if let Some(views) = json.get_mut("bufferViews").and_then(Value::as_array_mut) {
        for view in views {
            let buffer = view["buffer"].as_u64().unwrap_or(0) as usize;
            let offset = view["byteOffset"].as_u64().unwrap_or(0);
            let start = starts.get(buffer).copied().unwrap_or(0);
            view["buffer"] = json!(0);
            if start + offset > 0 {
                view["byteOffset"] = json!(start + offset);
            }
        }
    }
    // Images from files go into the binary chunk, which a file written
    // anywhere carries with it.
    for file in &doc.image_files {
        pad(&mut bin, 4, 0);
        let view = push_view(&mut json, bin.len(), file.bytes.len())?;
        bin.extend_from_slice(&file.bytes);
        let image = json["images"][file.image]
            .as_object_mut()
            .ok_or_else(|| ExportError::Gltf(format!("image {} is not an object", file.image)))?;
        image.remove("uri");
        image.insert("bufferView".into(), json!(view));
        image.insert("mimeType".into(), json!(file.media_type));
    }
    // The animation's data: times, then each channel's keys.
    pad(&mut bin, 16, 0);
    let view_start = bin.len();
    let mut accessors: Vec<Value> = Vec::new();
    let times: Vec<f32> = (0..clip.frames).map(|i| i as f32 / clip.fps).collect();
    let mut push = |values: &[f32], kind: &str, extra: Value, bin: &mut Vec<u8>| {
        let offset = bin.len() - view_start;
        for v in values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let components = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut a = json!({
            "componentType": 5126,
            "count": values.len() / components,
            "type": kind,
            "byteOffset": offset,
        });
        if let (Value::Object(a), Value::Object(extra)) = (&mut a, extra) {
            a.extend(extra);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let last = *times.last().unwrap_or(&0.0);
    let time = push(
        &times,
        "SCALAR",
        json!({"min": [0.0], "max": [last]}),
        &mut bin,
    );
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    for (node, keys) in &clip.rotations {
        let values: Vec<f32> = keys
            .iter()
            .flat_map(|q: &Quat| q.normalize().to_array())
            .collect();
        let output = push(&values, "VEC4", json!({}), &mut bin);
        channels
            .push(json!({"sampler": samplers.len(), "target": {"node": node, "path": "rotation"}}));
        samplers.push(json!({"input": time, "output": output, "interpolation": "LINEAR"}));
    }
    for (node, keys) in &clip.translations {
        let values: Vec<f32> = keys.iter().flat_map(|t: &Vec3| t.to_array()).collect();
        let output = push(&values, "VEC3", json!({}), &mut bin);
        channels.push(
            json!({"sampler": samplers.len(), "target": {"node": node, "path": "translation"}}),
        );
        samplers.push(json!({"input": time, "output": output, "interpolation": "LINEAR"}));
    }
    if values_not_finite(&bin[view_start..]) {
        return Err(ExportError::Gltf("the danced keys are not finite".into()));
    }
    let view = push_view(&mut json, view_start, bin.len() - view_start)?;
    let list = json["accessors"].as_array().map_or(0, Vec::len);
    for a in &mut accessors {
        a["bufferView"] = json!(view);
    }
    let shift = |v: &mut Value, key: &str| {
        if let Some(i) = v[key].as_u64() {
            v[key] = json!(i as usize + list);
        }
    };
    for s in &mut samplers {
        shift(s, "input");
        shift(s, "output");
    }
    append(&mut json, "accessors", accessors)?;
    let mut animation = json!({"name": name, "channels": channels, "samplers": samplers});
    if let Some(plan) = plan {
        animation["extras"] = json!({ "plan": plan });
    }
    append(&mut json, "animations", vec![animation])?;
    json["buffers"] = json!([{"byteLength": bin.len()}]);
    pack(&json, bin)
}

/// Appends a view of `length` bytes from `start` of the binary chunk to
/// the document's `bufferViews`, and returns its index.
fn push_view(json: &mut Value, start: usize, length: usize) -> Result<usize, ExportError> {
    let views = json
        .as_object_mut()
        .ok_or_else(|| ExportError::Gltf("the character's JSON is not an object".into()))?
        .entry("bufferViews")
        .or_insert_with(|| json!([]));
    let views = views
        .as_array_mut()
        .ok_or_else(|| ExportError::Gltf("bufferViews is not an array".into()))?;
    views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": length}));
    Ok(views.len() - 1)
}

/// A binary glTF of this JSON and binary chunk.
pub fn pack(json: &Value, mut bin: Vec<u8>) -> Result<Vec<u8>, ExportError> {
    let mut text = serde_json::to_vec(json).map_err(|e| ExportError::Gltf(e.to_string()))?;
    pad(&mut text, 4, b' ');
    pad(&mut bin, 4, 0);
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let total = u32::try_from(total)
        .map_err(|_| ExportError::Gltf(format!("{total} bytes is more than binary glTF holds")))?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
    out.extend_from_slice(&bin);
    Ok(out)
}

/// Whether any little-endian f32 in `bytes` is NaN or infinite.
fn values_not_finite(bytes: &[u8]) -> bool {
    bytes
        .chunks_exact(4)
        .any(|b| !f32::from_le_bytes([b[0], b[1], b[2], b[3]]).is_finite())
}

/// Appends `items` to the array at `key` of the document (made if absent).
fn append(json: &mut Value, key: &str, items: Vec<Value>) -> Result<(), ExportError> {
    let list = json
        .as_object_mut()
        .ok_or_else(|| ExportError::Gltf("the character's JSON is not an object".into()))?
        .entry(key)
        .or_insert_with(|| json!([]));
    list.as_array_mut()
        .ok_or_else(|| ExportError::Gltf(format!("`{key}` is not an array")))?
        .extend(items);
    Ok(())
}
