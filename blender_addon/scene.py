"""The bpy layer: puts a dance2gltf ``Dance`` into a Blender scene and
transfers a dance armature's motion onto another armature."""

import os
import tempfile

import bpy
import dance2gltf
import numpy as np
from mathutils import Quaternion

from . import core

#: Custom property marking an armature made from a song (its path).
SONG_PROPERTY = "dance2gltf_song"


def scene_fps(scene):
    """The scene's frame rate, frames per second."""
    return scene.render.fps / scene.render.fps_base


def set_fps(scene, fps):
    """Sets the scene's frame rate."""
    scene.render.fps = round(fps)
    scene.render.fps_base = 1.0


def add_dance(context, dance, add_mesh=True):
    """Adds a dance to the scene: its armature and action (through our glTF
    file and Blender's glTF importer, the mannequin mesh too if
    ``add_mesh``), the frame range, and the song as a sound strip. Returns
    the armature object."""
    scene = context.scene
    before = set(bpy.data.objects)
    with tempfile.TemporaryDirectory(prefix="dance2gltf-") as folder:
        path = os.path.join(folder, "dance.glb")
        dance.save_gltf(path)
        bpy.ops.import_scene.gltf(filepath=path, bone_heuristic="BLENDER")
    new = [o for o in bpy.data.objects if o not in before]
    armature = next(o for o in new if o.type == "ARMATURE")
    name = f"Dance {os.path.splitext(os.path.basename(dance.song))[0]}"
    armature.name = name
    armature[SONG_PROPERTY] = str(dance.song)
    if not add_mesh:
        for obj in new:
            if obj.type == "MESH":
                bpy.data.objects.remove(obj)
    fps = scene_fps(scene)
    scene.frame_start, scene.frame_end = core.frame_range(dance.frames, dance.fps, fps)
    scene.frame_set(scene.frame_start)
    add_sound(scene, str(dance.song), core.sound_start_frame(dance.start, fps), name)
    return armature


def add_sound(scene, path, frame_start, name):
    """Adds the song to the sequencer as a sound strip in a free channel."""
    editor = scene.sequence_editor or scene.sequence_editor_create()
    strips = editor.strips if hasattr(editor, "strips") else editor.sequences
    channel = max((s.channel for s in strips), default=0) + 1
    return strips.new_sound(name, path, channel, frame_start)


def dance_armatures(scene):
    """The armatures in the scene made from a song."""
    return [o for o in scene.objects if o.type == "ARMATURE" and SONG_PROPERTY in o]


def transfer(context, source, target, preset):
    """Keys ``target``'s bones over ``source``'s action so that each mapped
    bone turns in the world as its source bone does, and its root moves
    with the source's (scaled to the target's size). Returns the names of
    our bones that could not be mapped; raises ValueError when none can."""
    scene = context.scene
    mapping, missing = core.map_bones(
        dance2gltf, [b.name for b in source.data.bones], [b.name for b in target.data.bones], preset
    )
    if not mapping:
        raise ValueError(f"no bone of {target.name} matches the dance's bones ({preset})")
    first, last = (int(round(f)) for f in source.animation_data.action.frame_range)
    src_world = source.matrix_world.to_3x3()
    tgt_world = np.array(target.matrix_world.to_3x3())
    to_target = np.linalg.inv(tgt_world)
    src_rest = {
        b.name: np.array((src_world @ b.matrix_local.to_3x3()).normalized()) for b in source.data.bones
    }
    bones = sorted(target.data.bones, key=lambda b: len(b.parent_recursive))
    tgt_rest = {b.name: np.array(b.matrix_local.to_3x3().normalized()) for b in bones}
    tgt_parents = {b.name: b.parent.name if b.parent else None for b in bones}
    root = next(b.name for b in source.data.bones if b.parent is None)
    src_root_rest = np.array(source.matrix_world @ source.data.bones[root].head_local)
    tgt_root = mapping.get(root)
    scale = 1.0
    if tgt_root:
        tgt_height = (target.matrix_world @ target.data.bones[tgt_root].head_local).z
        if src_root_rest[2] > 1e-6 and tgt_height > 1e-6:
            scale = tgt_height / src_root_rest[2]
    for name in mapping.values():
        target.pose.bones[name].rotation_mode = "QUATERNION"
    keep = scene.frame_current
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        delta = {}
        for ours in mapping:
            world = np.array((src_world @ source.pose.bones[ours].matrix.to_3x3()).normalized())
            delta[ours] = to_target @ (world @ src_rest[ours].T) @ tgt_world
        basis = core.retarget_pose(delta, tgt_rest, tgt_parents, mapping)
        for name in mapping.values():
            bone = target.pose.bones[name]
            bone.rotation_quaternion = Quaternion(core.matrix_to_quat_wxyz(basis[name]))
            bone.keyframe_insert("rotation_quaternion", frame=frame)
        if tgt_root:
            head = np.array(source.matrix_world @ source.pose.bones[root].head)
            offset = to_target @ (head - src_root_rest)
            bone = target.pose.bones[tgt_root]
            bone.location = core.root_location(offset, tgt_rest[tgt_root], scale)
            bone.keyframe_insert("location", frame=frame)
    scene.frame_set(keep)
    return missing
