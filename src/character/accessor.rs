//! Buffer views and accessors: every one checked against the buffer it
//! points into, and the few the character reader needs read (positions,
//! joints, weights, inverse bind matrices).

use serde_json::Value;

use super::container::{Document, index};
use super::error::CharacterErrorKind as Kind;

/// An accessor's layout, checked against its view.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// Buffer, and the accessor's first byte in it.
    buffer: usize,
    start: usize,
    /// Bytes from one element to the next.
    stride: usize,
    count: usize,
    /// Components per element and bytes per component.
    components: usize,
    size: usize,
    component_type: u64,
    normalized: bool,
}

/// Bytes of one component of a glTF component type.
fn component_size(kind: u64) -> Option<usize> {
    match kind {
        5120 | 5121 => Some(1),
        5122 | 5123 => Some(2),
        5125 | 5126 => Some(4),
        _ => None,
    }
}

/// Components of one element of an accessor type.
fn type_components(kind: &str) -> Option<usize> {
    Some(match kind {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// The array at `key` of the document (empty if absent).
pub fn array<'a>(json: &'a Value, key: &str) -> Result<&'a [Value], Kind> {
    match json.get(key) {
        None => Ok(&[]),
        Some(Value::Array(a)) => Ok(a),
        Some(_) => Err(Kind::Json(format!("`{key}` is not an array"))),
    }
}

/// Checks every buffer view and accessor of the document: each view lies
/// within its buffer and each accessor within its view.
pub fn check(doc: &Document) -> Result<(), Kind> {
    let views = array(&doc.json, "bufferViews")?;
    for i in 0..views.len() {
        view(doc, i)?;
    }
    for i in 0..array(&doc.json, "accessors")?.len() {
        layout(doc, i)?;
    }
    Ok(())
}

/// A view's buffer, first byte, length and stride, checked.
fn view(doc: &Document, i: usize) -> Result<(usize, usize, usize, Option<usize>), Kind> {
    let views = array(&doc.json, "bufferViews")?;
    let v = views.get(i).ok_or_else(|| Kind::Index {
        what: "a buffer view index".into(),
        index: i as u64,
        count: format!("{} buffer views", views.len()),
    })?;
    let buffer = index(&v["buffer"], &format!("bufferView {i}'s buffer"))?;
    let data = doc
        .buffers
        .get(buffer as usize)
        .ok_or_else(|| Kind::Index {
            what: format!("bufferView {i}'s buffer"),
            index: buffer,
            count: format!("{} buffers", doc.buffers.len()),
        })?;
    let offset = match v.get("byteOffset") {
        Some(o) => index(o, &format!("bufferView {i}'s byteOffset"))?,
        None => 0,
    };
    let length = index(&v["byteLength"], &format!("bufferView {i}'s byteLength"))?;
    let end = offset.saturating_add(length);
    if end > data.len() as u64 {
        return Err(Kind::Data(format!(
            "bufferView {i} (bytes {offset} to {end}) lies past the end of buffer {buffer} ({} bytes)",
            data.len()
        )));
    }
    let stride = match v.get("byteStride") {
        Some(s) => Some(index(s, &format!("bufferView {i}'s byteStride"))? as usize),
        None => None,
    };
    Ok((buffer as usize, offset as usize, length as usize, stride))
}

/// An accessor's layout, checked against its view; `None` for an accessor
/// without a view (all zeros, or sparse only), which holds no bytes.
fn layout(doc: &Document, i: usize) -> Result<Option<Layout>, Kind> {
    let accessors = array(&doc.json, "accessors")?;
    let a = accessors.get(i).ok_or_else(|| Kind::Index {
        what: "an accessor index".into(),
        index: i as u64,
        count: format!("{} accessors", accessors.len()),
    })?;
    let component_type = index(
        &a["componentType"],
        &format!("accessor {i}'s componentType"),
    )?;
    let size = component_size(component_type)
        .ok_or_else(|| Kind::Json(format!("accessor {i} has component type {component_type}")))?;
    let components = a["type"]
        .as_str()
        .and_then(type_components)
        .ok_or_else(|| Kind::Json(format!("accessor {i} has type {}", a["type"])))?;
    let count = index(&a["count"], &format!("accessor {i}'s count"))?;
    let Some(view_index) = a.get("bufferView") else {
        return Ok(None);
    };
    let view_index = index(view_index, &format!("accessor {i}'s bufferView"))?;
    let (buffer, view_start, view_length, stride) = view(doc, view_index as usize)?;
    let offset = match a.get("byteOffset") {
        Some(o) => index(o, &format!("accessor {i}'s byteOffset"))?,
        None => 0,
    };
    let element = (components * size) as u64;
    let stride = stride.map_or(element, |s| s as u64).max(element);
    let needed = if count == 0 {
        0
    } else {
        (count - 1)
            .checked_mul(stride)
            .and_then(|n| n.checked_add(element))
            .and_then(|n| n.checked_add(offset))
            .unwrap_or(u64::MAX)
    };
    if needed > view_length as u64 {
        return Err(Kind::Data(format!(
            "accessor {i} claims {count} elements ({needed} bytes), but bufferView {view_index} holds {view_length}"
        )));
    }
    Ok(Some(Layout {
        buffer,
        start: view_start + offset as usize,
        stride: stride as usize,
        count: count as usize,
        components,
        size,
        component_type,
        normalized: a["normalized"].as_bool().unwrap_or(false),
    }))
}

/// One component as an f32: floats as they are, integers as they are or,
/// where normalised, scaled to [0, 1] (or [-1, 1]).
fn component(bytes: &[u8], kind: u64, normalized: bool) -> f32 {
    let raw = |n: usize| {
        let mut b = [0u8; 4];
        b[..n].copy_from_slice(&bytes[..n]);
        b
    };
    match kind {
        5126 => f32::from_le_bytes(raw(4)),
        5121 => {
            let v = f32::from(bytes[0]);
            if normalized { v / 255.0 } else { v }
        }
        5120 => {
            let v = f32::from(bytes[0] as i8);
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        5123 => {
            let v = f32::from(u16::from_le_bytes([bytes[0], bytes[1]]));
            if normalized { v / 65535.0 } else { v }
        }
        5122 => {
            let v = f32::from(i16::from_le_bytes([bytes[0], bytes[1]]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        _ => u32::from_le_bytes(raw(4)) as f32,
    }
}

/// An accessor's elements as f32 components (`components` of them per
/// element, which the accessor must have), or `None` for an accessor with
/// no view. Integer components are read as [`component`] reads them.
pub fn read(doc: &Document, i: usize, components: usize) -> Result<Option<Vec<f32>>, Kind> {
    let Some(l) = layout(doc, i)? else {
        return Ok(None);
    };
    if l.components != components {
        return Err(Kind::Json(format!(
            "accessor {i} has {} components, {components} expected",
            l.components
        )));
    }
    let data = &doc.buffers[l.buffer];
    let mut out = Vec::with_capacity(l.count * components);
    for k in 0..l.count {
        let at = l.start + k * l.stride;
        for c in 0..components {
            let from = at + c * l.size;
            out.push(component(
                &data[from..from + l.size],
                l.component_type,
                l.normalized,
            ));
        }
    }
    Ok(Some(out))
}

/// Whether an accessor holds floats.
pub fn is_float(doc: &Document, i: usize) -> bool {
    array(&doc.json, "accessors")
        .ok()
        .and_then(|a| a.get(i))
        .is_some_and(|a| a["componentType"].as_u64() == Some(5126))
}
