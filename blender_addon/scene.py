"""The bpy layer: puts a dance2gltf ``Dance`` into a Blender scene and
transfers a dance armature's motion onto another armature."""

import os
import tempfile

import bpy
import dance2gltf
import numpy as np

from . import core

#: Custom property marking an armature made from a song (its path).
SONG_PROPERTY = "dance2gltf_song"
#: Custom property with how the armature's dance was made (``core.recipe``),
#: so that Transfer Dance can ask the core for the same dance.
RECIPE_PROPERTY = "dance2gltf_recipe"
#: Custom property with the dance's plan (``Dance.plan``): its bars, which
#: Dance Bars Again and Mirror Bar change.
PLAN_PROPERTY = "dance2gltf_plan"
#: Custom property of an armature a dance was transferred onto: the dance
#: armature's name, and the bone-name preset used.
TRANSFERRED_PROPERTY = "dance2gltf_transferred_from"
PRESET_PROPERTY = "dance2gltf_preset"
#: The dances made in this session, by recipe.
_DANCES = {}
#: The enum value of linear interpolation in ``Keyframe.interpolation``.
INTERPOLATION_LINEAR = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def scene_fps(scene):
    """The scene's frame rate, frames per second."""
    return scene.render.fps / scene.render.fps_base


def set_fps(scene, fps):
    """Sets the scene's frame rate."""
    scene.render.fps = round(fps)
    scene.render.fps_base = 1.0


def add_dance(context, dance, add_mesh=True, recipe=None):
    """Adds a dance to the scene: its armature and action (through our glTF
    file and Blender's glTF importer, the mannequin mesh too if
    ``add_mesh``), the frame range, and the song as a sound strip. The
    armature keeps ``recipe`` (``core.recipe``), with which Transfer Dance
    asks the core for the dance again. Returns the armature object."""
    scene = context.scene
    new = _import(dance)
    armature = next(o for o in new if o.type == "ARMATURE")
    name = f"Dance {os.path.splitext(os.path.basename(dance.song))[0]}"
    armature.name = name
    armature[SONG_PROPERTY] = str(dance.song)
    if recipe is not None:
        armature[RECIPE_PROPERTY] = recipe
        _DANCES[recipe] = dance
    if not add_mesh:
        for obj in new:
            if obj.type == "MESH":
                bpy.data.objects.remove(obj)
    set_plan(scene, armature, dance)
    fps = scene_fps(scene)
    scene.frame_start, scene.frame_end = core.frame_range(
        dance.frames, dance.fps, fps, looped=dance.loop is not None
    )
    scene.frame_set(scene.frame_start)
    add_sound(scene, str(dance.song), core.sound_start_frame(dance.start, fps), name)
    return armature


def _import(dance):
    """Imports the dance through our glTF file and Blender's glTF importer;
    returns the objects it made."""
    before = set(bpy.data.objects)
    with tempfile.TemporaryDirectory(prefix="dance2gltf-") as folder:
        path = os.path.join(folder, "dance.glb")
        dance.save_gltf(path)
        bpy.ops.import_scene.gltf(filepath=path, bone_heuristic="BLENDER")
    return [o for o in bpy.data.objects if o not in before]


def set_plan(scene, armature, dance):
    """Keeps the dance's plan on its armature and puts a timeline marker on
    each bar's downbeat ("Bar 1", "Bar 2", ...; the bars' earlier markers
    go), or takes them away for a dance without one."""
    for marker in [m for m in scene.timeline_markers if core.marker_bar(m.name) is not None]:
        scene.timeline_markers.remove(marker)
    plan = dance.plan
    if plan is None:
        armature.pop(PLAN_PROPERTY, None)
        return
    armature[PLAN_PROPERTY] = plan
    for name, frame in core.bar_markers(dance2gltf, plan, scene_fps(scene)):
        # Unselected: a selection is the user's choice of bars.
        scene.timeline_markers.new(name, frame=frame).select = False


def dance_source(obj):
    """The dance armature behind ``obj``: itself when it is one, the one
    its dance was transferred from, or None."""
    if obj is None or obj.type != "ARMATURE":
        return None
    if SONG_PROPERTY in obj:
        return obj
    source = bpy.data.objects.get(obj.get(TRANSFERRED_PROPERTY, ""))
    return source if source is not None and SONG_PROPERTY in source else None


def redance(context, armature, plan, again=None):
    """Dances the plan ``plan`` again for the dance armature ``armature``
    (the bars ``again`` names composed anew, ``core.dance_again``) and puts
    the new dance on it: its action's keys, plan, markers and recipe; then
    on every armature the dance was transferred onto. Raises ValueError
    for a plan the core refuses."""
    dance, recipe = core.dance_again(dance2gltf, armature[RECIPE_PROPERTY], plan, again)
    new = _import(dance)
    imported = next(o for o in new if o.type == "ARMATURE")
    old = armature.animation_data.action
    action = imported.animation_data.action
    armature.animation_data.action = action
    slots = getattr(action, "slots", None)
    if slots:
        armature.animation_data.action_slot = slots[0]
    # The new action takes the old one's place and name (undo brings the
    # old one back).
    name = old.name
    bpy.data.actions.remove(old)
    action.name = name
    for obj in new:
        bpy.data.objects.remove(obj)
    armature[RECIPE_PROPERTY] = recipe
    _DANCES[recipe] = dance
    set_plan(context.scene, armature, dance)
    for target in context.scene.objects:
        if target.type == "ARMATURE" and target.get(TRANSFERRED_PROPERTY) == armature.name:
            transfer(context, armature, target, target.get(PRESET_PROPERTY, "AUTO"))
    context.scene.frame_set(context.scene.frame_current)
    return dance


def add_sound(scene, path, frame_start, name):
    """Adds the song to the sequencer as a sound strip in a free channel."""
    editor = scene.sequence_editor or scene.sequence_editor_create()
    strips = editor.strips if hasattr(editor, "strips") else editor.sequences
    channel = max((s.channel for s in strips), default=0) + 1
    return strips.new_sound(name, path, channel, frame_start)


def dance_armatures(scene):
    """The armatures in the scene made from a song."""
    return [o for o in scene.objects if o.type == "ARMATURE" and SONG_PROPERTY in o]


def _dance_for(source):
    """The core's dance of a dance armature: the one this session made, or
    the same made again from the recipe the armature keeps."""
    text = source.get(RECIPE_PROPERTY)
    if text is None:
        raise ValueError(f"{source.name} does not say how it was danced: import its song again")
    if text not in _DANCES:
        _DANCES[text] = core.dance_of(dance2gltf, text)
    return _DANCES[text]


def _mesh_bounds(target, names):
    """Per bone of ``target`` (in ``names``' order), the box in the world
    of the skinned mesh it moves at rest, or None: the vertices of the
    meshes it deforms that weigh most on it. Objects parented to a bone are
    left out: Blender's glTF importer may hang them turned from where the
    file puts them (RobotExpressive's boots come in turned half a turn
    about the foot bone), and the core reads the feet's boxes to tell a
    rig's front from its back."""
    index = {name: i for i, name in enumerate(names)}
    boxes = [None] * len(names)

    def grow(i, points):
        lo, hi = points.min(axis=0), points.max(axis=0)
        if boxes[i] is not None:
            lo, hi = np.minimum(lo, boxes[i][0]), np.maximum(hi, boxes[i][1])
        boxes[i] = (lo, hi)

    for obj in bpy.data.objects:
        if obj.type != "MESH" or not any(
            mod.type == "ARMATURE" and mod.object == target for mod in obj.modifiers
        ):
            continue
        mesh = obj.data
        count = len(mesh.vertices)
        co = np.empty(count * 3)
        mesh.vertices.foreach_get("co", co)
        m = np.array(obj.matrix_world)
        points = co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]
        group_bone = {g.index: index.get(g.name) for g in obj.vertex_groups}
        best = np.full(count, -1)
        for v in mesh.vertices:
            top = max(v.groups, key=lambda g: g.weight, default=None)
            if top is not None and top.weight > 0 and group_bone.get(top.group) is not None:
                best[v.index] = group_bone[top.group]
        for i in np.unique(best[best >= 0]):
            grow(int(i), points[best == i])
    return [None if b is None else (tuple(b[0]), tuple(b[1])) for b in boxes]


def transfer(context, source, target, preset):
    """Keys ``target``'s bones with the core's retargeting of ``source``'s
    dance (``Dance.retarget_rig``, as ``dance2gltf SONG --character`` does
    it): the target's rest pose goes to the core, the keys come back.
    Returns the names of our bones that could not be mapped; raises
    ValueError when the target is not a humanoid."""
    scene = context.scene
    dance = _dance_for(source)
    bones = list(target.data.bones)
    names = [b.name for b in bones]
    index = {name: i for i, name in enumerate(names)}
    parents = [index[b.parent.name] if b.parent else None for b in bones]
    rest = [np.array(b.matrix_local) for b in bones]
    # The core sees the rig in the world, as the character's file puts it.
    world = np.array(target.matrix_world)
    result = dance.retarget_rig(
        names,
        parents,
        [(world @ m).tolist() for m in rest],
        _mesh_bounds(target, names),
        preset=core.preset_name(preset),
    )
    frames = core.key_frames(result["frames"], result["fps"], scene_fps(scene))
    target.animation_data_create()
    action = bpy.data.actions.new(f"{target.name} {source.name}")
    target.animation_data.action = action
    target[TRANSFERRED_PROPERTY] = source.name
    target[PRESET_PROPERTY] = preset
    for bone in target.pose.bones:
        bone.rotation_mode = "QUATERNION"
        bone.matrix_basis.identity()
        bone.location = (0, 0, 0)
        bone.rotation_quaternion = (1, 0, 0, 0)
        bone.scale = (1, 1, 1)
    # The bones the core turns, and those it only moves (the bone that
    # carries the hips and legs, feet placed in the world).
    for name in {**result["rotations"], **result["translations"]}:
        i = index[name]
        parent = parents[i]
        rotations = result["rotations"].get(name)
        moved = result["translations"].get(name)
        if parent is None:
            local = rest[i]
            rotations, moved = core.to_armature(world, rotations, moved)
        else:
            local = np.linalg.inv(rest[parent]) @ rest[i]
        quats, locations = core.bone_keys(local, rotations, moved)
        if quats is not None:
            _key(action, target, name, "rotation_quaternion", frames, quats)
        if locations is not None:
            _key(action, target, name, "location", frames, locations)
    scene.frame_set(scene.frame_current)
    return result["missing"]


def _key(action, target, bone, prop, frames, values):
    """Keys one pose bone property at ``frames`` with ``values`` (frames x
    channels), linearly interpolated as glTF's samplers are."""
    path = f'pose.bones["{bpy.utils.escape_identifier(bone)}"].{prop}'
    for channel in range(values.shape[1]):
        curve = action.fcurve_ensure_for_datablock(target, path, index=channel, group_name=bone)
        points = curve.keyframe_points
        points.add(len(frames))
        co = np.empty(2 * len(frames))
        co[0::2], co[1::2] = frames, values[:, channel]
        points.foreach_set("co", co)
        points.foreach_set("interpolation", [INTERPOLATION_LINEAR] * len(frames))
        curve.update()
