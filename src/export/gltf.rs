//! glTF 2.0 writer: the armature as a node hierarchy and a skin, the
//! mannequin as a skinned mesh, the clip as one animation with LINEAR
//! samplers (seconds), in metres with +Y up and the dancer facing +Z.
//!
//! Layout: nodes 0..22 are the bones in [`Bone::ALL`] order (node 0, `Hips`,
//! is the root of the skeleton); the last node holds the mesh and the skin and
//! sits at the scene's root beside `Hips`, as the spec asks of skinned meshes.
//! With root motion ([`Metadata::root`]) a `Root` node follows the mesh's:
//! the skin's last joint and the skeleton's root, at the floor, with `Hips`
//! its child, carrying the travel.
//! The scene's `extras` carry the dance's name, song file, style, frame rate
//! and audio offset; with locked feet, each foot node's `extras` carry that
//! foot's contacts as frame ranges ([`contact_extras`]).

use std::path::Path;

use glam::Mat4;
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

use crate::retarget::mannequin::Mesh;
use crate::retarget::{Armature, Contacts};
use crate::skeleton::{BONE_COUNT, Bone, Clip, FootPart, Side};

use super::{ExportError, File, Metadata, check};

/// Name of the node holding the mannequin mesh.
pub const MESH_NODE: &str = "Mannequin";

/// The mannequin's base colour (linear RGBA): a light neutral grey.
pub const MANNEQUIN_COLOR: [f32; 4] = [0.6, 0.6, 0.6, 1.0];

/// Name of the root bone that carries the travel, with root motion.
pub const ROOT_NODE: &str = "Root";

/// Name of the skin (Blender names the imported armature after it).
pub const SKIN_NAME: &str = "Armature";

/// A binary glTF file's bytes.
pub fn glb(armature: &Armature, clip: &Clip, meta: &Metadata) -> Result<Vec<u8>, ExportError> {
    let (root, bin) = document(armature, clip, meta, None)?;
    let json = root
        .to_vec()
        .map_err(|e| ExportError::Gltf(e.to_string()))?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0, // to_vec computes it
        },
        json: json.into(),
        bin: Some(bin.into()),
    };
    glb.to_vec().map_err(|e| ExportError::Gltf(e.to_string()))
}

/// A JSON glTF file for `path` and its buffer beside it, with the same stem
/// and the extension `.bin`: the buffer first, then the JSON.
pub fn gltf_files(
    path: &Path,
    armature: &Armature,
    clip: &Clip,
    meta: &Metadata,
) -> Result<Vec<File>, ExportError> {
    let bin_path = path.with_extension("bin");
    let uri = bin_path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| ExportError::UnknownFormat(path.to_path_buf()))?
        .to_string();
    let (root, bin) = document(armature, clip, meta, Some(uri))?;
    let json = root
        .to_vec_pretty()
        .map_err(|e| ExportError::Gltf(e.to_string()))?;
    Ok(vec![
        File {
            path: bin_path,
            bytes: bin,
        },
        File {
            path: path.to_path_buf(),
            bytes: json,
        },
    ])
}

/// Accumulates the binary buffer and the views and accessors into it.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

/// How an accessor's components are stored.
#[derive(Clone, Copy)]
enum Data<'a> {
    F32(&'a [f32]),
    U8(&'a [u8]),
    U16(&'a [u16]),
}

impl Builder {
    /// Adds a buffer view holding `data` (4-byte aligned) and an accessor of
    /// `count` elements of type `ty` over it; `bounds` adds min/max.
    fn accessor(
        &mut self,
        data: Data,
        ty: json::accessor::Type,
        target: Option<json::buffer::Target>,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        let (component, len) = match data {
            Data::F32(v) => {
                v.iter().for_each(|x| self.bin.extend(x.to_le_bytes()));
                (json::accessor::ComponentType::F32, v.len())
            }
            Data::U8(v) => {
                self.bin.extend_from_slice(v);
                (json::accessor::ComponentType::U8, v.len())
            }
            Data::U16(v) => {
                v.iter().for_each(|x| self.bin.extend(x.to_le_bytes()));
                (json::accessor::ComponentType::U16, v.len())
            }
        };
        let width = ty.multiplicity();
        let (min, max) = match (bounds, data) {
            (true, Data::F32(v)) => {
                let (mut lo, mut hi) = (vec![f32::INFINITY; width], vec![f32::NEG_INFINITY; width]);
                for chunk in v.chunks(width) {
                    for (k, x) in chunk.iter().enumerate() {
                        lo[k] = lo[k].min(*x);
                        hi[k] = hi[k].max(*x);
                    }
                }
                (Some(f32_values(lo)), Some(f32_values(hi)))
            }
            _ => (None, None),
        };
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(self.bin.len() - offset),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        });
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(len / width),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(ty),
            min: min.map(json::Value::Array),
            max: max.map(json::Value::Array),
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}

/// A foot node's extras: `{"contacts": {"heel": [[first, last], ...],
/// "toe": [[first, last], ...]}}`, the frames (inclusive, at the scene's
/// `fps`) during which the foot's heel and toe stand on the floor, held in
/// place: the foot bone's head over each heel contact, the toe bone's head
/// over each toe contact.
pub fn contact_extras(contacts: &Contacts, side: Side) -> serde_json::Value {
    let ranges = |part: FootPart| -> Vec<[usize; 2]> {
        contacts
            .frame_ranges(side, part)
            .into_iter()
            .map(|(first, last)| [first, last])
            .collect()
    };
    serde_json::json!({
        "contacts": {
            "heel": ranges(FootPart::Heel),
            "toe": ranges(FootPart::Toe),
        }
    })
}

/// The mannequin's material: a matte neutral grey. Without one, glTF's
/// default (metallic 1.0) renders black in any viewer that has no
/// environment map to reflect (three.js, model-viewer, Godot, Unity under
/// plain lights).
fn gather_material() -> json::Material {
    json::Material {
        name: Some(MESH_NODE.to_string()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(MANNEQUIN_COLOR),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.65),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// JSON numbers for accessor bounds.
fn f32_values(v: Vec<f32>) -> Vec<json::Value> {
    v.into_iter().map(json::Value::from).collect()
}

/// Builds the glTF document and its binary buffer. `bin_uri` names the
/// buffer's file for `.gltf`; `None` embeds it as the GLB's BIN chunk. Each
/// glTF object is gathered by one function below, in the order of the
/// layout the module header gives.
pub fn document(
    armature: &Armature,
    clip: &Clip,
    meta: &Metadata,
    bin_uri: Option<String>,
) -> Result<(json::Root, Vec<u8>), ExportError> {
    check(clip)?;
    let mut b = Builder {
        root: json::Root::default(),
        bin: Vec::new(),
    };
    b.root.asset.generator = Some(format!("dance2gltf {}", env!("CARGO_PKG_VERSION")));
    for bone in Bone::ALL {
        let node = gather_bone(armature, meta, bone)?;
        b.root.push(node);
    }
    let root_node = json::Index::<json::Node>::new(BONE_COUNT as u32 + 1);
    let skin = gather_skin(&mut b, armature, meta.root.is_some().then_some(root_node));
    let mesh = gather_mesh(&mut b, armature);
    let mesh_node = b.root.push(json::Node {
        name: Some(MESH_NODE.to_string()),
        mesh: Some(mesh),
        skin: Some(skin),
        ..Default::default()
    });
    let top = match &meta.root {
        Some(_) => b.root.push(gather_root()),
        None => json::Index::new(0),
    };
    debug_assert!(
        meta.root.is_none() || top == root_node,
        "the root node is where the skin says"
    );
    let animation = gather_animation(&mut b, clip, meta, top)?;
    b.root.push(animation);
    let scene = gather_scene(clip, meta, vec![top, mesh_node])?;
    let scene = b.root.push(scene);
    b.root.scene = Some(scene);
    let buffer = gather_buffer(&mut b, bin_uri);
    b.root.push(buffer);
    Ok((b.root, b.bin))
}

/// JSON for an object's `extras`.
fn raw_extras(value: &serde_json::Value) -> Result<json::extras::Extras, ExportError> {
    serde_json::value::to_raw_value(value)
        .map(Some)
        .map_err(|e| ExportError::Gltf(e.to_string()))
}

/// A bone's node: its rest offset and rotation, its children, and for a
/// foot with locked feet, the foot's contacts ([`contact_extras`]).
fn gather_bone(
    armature: &Armature,
    meta: &Metadata,
    bone: Bone,
) -> Result<json::Node, ExportError> {
    let i = bone.index();
    let children: Vec<json::Index<json::Node>> = bone
        .children()
        .map(|c| json::Index::new(c.index() as u32))
        .collect();
    let foot_of = Side::BOTH.into_iter().find(|s| s.leg()[2] == bone);
    let extras = match (&meta.contacts, foot_of) {
        (Some(contacts), Some(side)) => raw_extras(&contact_extras(contacts, side))?,
        _ => None,
    };
    Ok(json::Node {
        name: Some(bone.name().to_string()),
        extras,
        translation: Some(armature.offsets[i].to_array()),
        rotation: Some(json::scene::UnitQuaternion(
            armature.rest_local[i].to_array(),
        )),
        children: (!children.is_empty()).then_some(children),
        ..Default::default()
    })
}

/// The root bone above `Hips` that carries the travel: at rest at the
/// origin.
fn gather_root() -> json::Node {
    json::Node {
        name: Some(ROOT_NODE.to_string()),
        children: Some(vec![json::Index::new(0)]),
        ..Default::default()
    }
}

/// The skin over every bone (and the root bone, `root`, last): its inverse
/// bind matrices are the inverses of the rest world transforms.
fn gather_skin(
    b: &mut Builder,
    armature: &Armature,
    root: Option<json::Index<json::Node>>,
) -> json::Index<json::Skin> {
    let mut ibm: Vec<f32> = armature
        .rest_globals()
        .iter()
        .flat_map(|g| {
            Mat4::from_rotation_translation(g.rotation, g.position)
                .inverse()
                .to_cols_array()
        })
        .collect();
    if root.is_some() {
        ibm.extend(Mat4::IDENTITY.to_cols_array());
    }
    let ibm = b.accessor(Data::F32(&ibm), json::accessor::Type::Mat4, None, false);
    b.root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm),
        joints: (0..BONE_COUNT as u32)
            .map(json::Index::new)
            .chain(root)
            .collect(),
        name: Some(SKIN_NAME.to_string()),
        skeleton: Some(root.unwrap_or(json::Index::new(0))),
    })
}

/// The mannequin's skinned mesh, fitted to the armature.
fn gather_mesh(b: &mut Builder, armature: &Armature) -> json::Index<json::Mesh> {
    use json::accessor::Type;
    use json::mesh::Semantic;
    let mesh = Mesh::mannequin(armature);
    let flat3 = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    let joints: Vec<u8> = mesh.joints.iter().flatten().copied().collect();
    let weights: Vec<f32> = mesh.weights.iter().flatten().copied().collect();
    let vertex = Some(json::buffer::Target::ArrayBuffer);
    let mut attributes = std::collections::BTreeMap::new();
    let positions = b.accessor(Data::F32(&flat3(&mesh.positions)), Type::Vec3, vertex, true);
    attributes.insert(Valid(Semantic::Positions), positions);
    let normals = b.accessor(Data::F32(&flat3(&mesh.normals)), Type::Vec3, vertex, false);
    attributes.insert(Valid(Semantic::Normals), normals);
    let joints = b.accessor(Data::U8(&joints), Type::Vec4, vertex, false);
    attributes.insert(Valid(Semantic::Joints(0)), joints);
    let weights = b.accessor(Data::F32(&weights), Type::Vec4, vertex, false);
    attributes.insert(Valid(Semantic::Weights(0)), weights);
    let indices = b.accessor(
        Data::U16(&mesh.indices),
        Type::Scalar,
        Some(json::buffer::Target::ElementArrayBuffer),
        false,
    );
    let material = b.root.push(gather_material());
    b.root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(MESH_NODE.to_string()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    })
}

/// The dance as one animation: one shared time input, then the hips'
/// translation and every bone's rotation, and with root motion the root
/// node's (`top`) translation and rotation; LINEAR.
fn gather_animation(
    b: &mut Builder,
    clip: &Clip,
    meta: &Metadata,
    top: json::Index<json::Node>,
) -> Result<json::Animation, ExportError> {
    let times: Vec<f32> = (0..clip.poses.len())
        .map(|k| (k as f64 / clip.fps as f64) as f32)
        .collect();
    let input = b.accessor(Data::F32(&times), json::accessor::Type::Scalar, None, true);
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut channel = |node: u32, path, output| {
        let sampler = json::Index::push(
            &mut samplers,
            json::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input,
                interpolation: Valid(json::animation::Interpolation::Linear),
                output,
            },
        );
        channels.push(json::animation::Channel {
            sampler,
            target: json::animation::Target {
                extensions: None,
                extras: Default::default(),
                node: json::Index::new(node),
                path: Valid(path),
            },
            extensions: None,
            extras: Default::default(),
        });
    };
    let roots: Vec<f32> = clip.poses.iter().flat_map(|p| p.root.to_array()).collect();
    let out = b.accessor(Data::F32(&roots), json::accessor::Type::Vec3, None, false);
    channel(0, json::animation::Property::Translation, out);
    for bone in Bone::ALL {
        let q: Vec<f32> = clip
            .poses
            .iter()
            .flat_map(|p| p.rotations[bone.index()].normalize().to_array())
            .collect();
        let out = b.accessor(Data::F32(&q), json::accessor::Type::Vec4, None, false);
        channel(
            bone.index() as u32,
            json::animation::Property::Rotation,
            out,
        );
    }
    if let Some(track) = &meta.root {
        let at: Vec<f32> = track.positions.iter().flat_map(|p| p.to_array()).collect();
        let out = b.accessor(Data::F32(&at), json::accessor::Type::Vec3, None, false);
        channel(
            top.value() as u32,
            json::animation::Property::Translation,
            out,
        );
        let mut turns: Vec<glam::Quat> = (0..track.headings.len())
            .map(|i| track.rotation(i))
            .collect();
        crate::skeleton::short_way(&mut turns);
        let q: Vec<f32> = turns.iter().flat_map(|q| q.to_array()).collect();
        let out = b.accessor(Data::F32(&q), json::accessor::Type::Vec4, None, false);
        channel(top.value() as u32, json::animation::Property::Rotation, out);
    }
    let extras = match &meta.plan {
        Some(plan) => raw_extras(&serde_json::json!({ "plan": plan }))?,
        None => Default::default(),
    };
    Ok(json::Animation {
        extensions: None,
        extras,
        channels,
        name: Some(meta.name.clone().unwrap_or_else(|| "Dance".to_string())),
        samplers,
    })
}

/// The scene of `nodes`, its `extras` naming the dance, its song, style,
/// frame rate and audio offset.
fn gather_scene(
    clip: &Clip,
    meta: &Metadata,
    nodes: Vec<json::Index<json::Node>>,
) -> Result<json::Scene, ExportError> {
    let extras = serde_json::json!({
        "name": meta.name,
        "song": meta.song,
        "style": meta.style,
        "fps": clip.fps,
        "audio_offset": meta.audio_offset,
    });
    Ok(json::Scene {
        extensions: None,
        extras: raw_extras(&extras)?,
        name: meta.name.clone(),
        nodes,
    })
}

/// The one buffer, padded to 4 bytes: a file named `uri`, or the GLB's BIN
/// chunk when `None`.
fn gather_buffer(b: &mut Builder, uri: Option<String>) -> json::Buffer {
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    json::Buffer {
        byte_length: USize64::from(b.bin.len()),
        name: None,
        uri,
        extensions: None,
        extras: Default::default(),
    }
}
