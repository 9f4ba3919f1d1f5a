"""The Blender extension, installed from its zip into a clean user folder:
the import operator (armature, action, sound strip, frame range), renders,
joint positions against the Python module, the transfer onto Mixamo-,
Rigify- and VRM-named armatures, and a bad song's error."""

import importlib
import math
import pathlib

import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import REPO, SONG_SECONDS

TOLERANCE = 0.01  # metres
# What the shipped model's small moves still clear, well above float noise.
TRAVEL = 0.01  # metres the hips move
SWING = 2.0  # degrees an upper arm turns


def reset(fps=25):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    return scene


def blender_point(p):
    """glTF axes (+Y up, metres) to Blender's (+Z up): (x, -z, y)."""
    return Vector((p[0], -p[2], p[1]))


def import_song(song, **options):
    result = bpy.ops.import_scene.dance_from_music(filepath=str(song), **options)
    assert result == {"FINISHED"}
    (arm,) = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    return arm


def action_keys(action, obj):
    """Frames of all keys of the object's action (Blender 5.0 channelbags)."""
    from bpy_extras import anim_utils

    bag = anim_utils.action_get_channelbag_for_slot(action, obj.animation_data.action_slot)
    assert bag is not None and len(bag.fcurves) > 0
    return sorted({k.co.x for fc in bag.fcurves for k in fc.keyframe_points})


def test_zip_installs_and_enables(extension, d2g):
    assert extension in bpy.context.preferences.addons
    user = pathlib.Path(bpy.utils.resource_path("USER")).resolve()
    assert pathlib.Path(d2g.__file__).resolve().is_relative_to(user), (
        f"dance2gltf comes from {d2g.__file__}, not the extension's wheel"
    )
    assert hasattr(bpy.types, "IMPORT_SCENE_OT_dance_from_music")
    assert hasattr(bpy.types, "POSE_OT_dance_transfer")
    assert hasattr(bpy.types, "VIEW3D_PT_dance")
    entries = bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()
    assert any(f.__module__.startswith(extension) for f in entries), "File > Import entry"


def test_the_file_browser_offers_every_format_the_core_decodes(extension, d2g):
    props = bpy.ops.import_scene.dance_from_music.get_rna_type().properties
    offered = props["filter_glob"].default.split(";")
    missing = [e for e in d2g.SONG_EXTENSIONS if f"*.{e}" not in offered]
    assert not missing, f"the file browser does not offer {missing}"


@pytest.mark.parametrize("fps", [25, 30])
def test_import_operator(extension, song, fps):
    scene = reset(fps)
    arm = import_song(song, style="auto", seed=0, use_scene_fps=True, add_mesh=True)
    names = {b.name for b in arm.data.bones}
    assert {"Hips", "Spine", "Head", "LeftArm", "RightForeArm", "LeftFoot", "RightToeBase"} <= names
    assert len(names) == 22
    meshes = [o for o in scene.objects if o.type == "MESH" and o.find_armature() is arm]
    assert meshes, "the mannequin is skinned to the armature"
    action = arm.animation_data.action
    keys = action_keys(action, arm)
    assert keys[0] == pytest.approx(0, abs=1e-3)
    # Keys at the scene's frame rate across the whole song.
    assert keys[-1] == pytest.approx(SONG_SECONDS * fps, abs=2)
    assert np.allclose(np.diff(keys), 1, atol=1e-3)
    assert (scene.frame_start, scene.frame_end) == (0, round(keys[-1]))
    assert scene.render.fps == fps
    strips = list(scene.sequence_editor.strips)
    assert len(strips) == 1 and strips[0].type == "SOUND"
    assert pathlib.Path(bpy.path.abspath(strips[0].sound.filepath)) == song
    assert strips[0].frame_start == 0
    assert strips[0].frame_final_duration == pytest.approx(SONG_SECONDS * fps, abs=2)


def test_import_without_mesh_at_the_models_rate(extension, song):
    scene = reset(24)
    arm = import_song(song, use_scene_fps=False, add_mesh=False, engine="model")
    assert scene.render.fps == 25
    assert not [o for o in scene.objects if o.type == "MESH"]
    assert action_keys(arm.animation_data.action, arm)[-1] == pytest.approx(SONG_SECONDS * 25, abs=2)


def test_the_lock_feet_checkbox(extension, song):
    reset(25)
    locked = import_song(song)
    assert "contacts" in locked.pose.bones["LeftFoot"]
    reset(25)
    free = import_song(song, foot_lock=False)
    assert "contacts" not in free.pose.bones["LeftFoot"]
    settings = bpy.context.scene.dance_settings
    assert settings.foot_lock is True


def test_invoke_with_a_song_runs_at_once_in_background_mode(extension, song):
    # The panel's button invokes the operator with the song already chosen;
    # without a window (background mode) it dances synchronously.
    scene = reset(25)
    result = bpy.ops.import_scene.dance_from_music("INVOKE_DEFAULT", filepath=str(song))
    assert result == {"FINISHED"}
    assert [o.type for o in scene.objects].count("ARMATURE") == 1


def bone_heads(arm):
    return {b.name: (arm.matrix_world @ b.head).copy() for b in arm.pose.bones}


def test_a_loop_for_games_on_a_root_bone(extension, song, d2g):
    """A 2-bar loop with its travel on a root bone: the armature has the
    root with the hips under it, the frame range is the loop (its last key,
    the first again, left out, so that playback goes round), the song plays
    from the loop's downbeat, and every bone is where the plain dance puts
    it."""
    scene = reset(25)
    arm = import_song(song, loop_bars="2", root_motion="root")
    assert arm.data.bones["Hips"].parent.name == "Root"
    assert len(arm.data.bones) == 23
    dance = d2g.synthesize(str(song), loop=2, root_motion="root")
    loop = dance.loop
    last = round(loop["seconds"] * 25)
    assert (scene.frame_start, scene.frame_end) == (0, last - 1)
    (strip,) = scene.sequence_editor.strips
    assert strip.frame_start == -round(loop["start"] * 25)
    assert arm.animation_data.action.name.startswith(dance.clip_name)
    scene.frame_set(0)
    first = bone_heads(arm)
    scene.frame_set(last)
    end = bone_heads(arm)
    worst = max((first[n] - end[n]).length for n in first)
    assert worst < 1e-4, f"the loop's end is {worst} m from its start"
    # The same loop with the travel on the hips: every bone but the root
    # where the root's loop puts it, at a few frames.
    frames = (0, last // 3, (2 * last) // 3)
    with_root = {}
    for frame in frames:
        scene.frame_set(frame)
        with_root[frame] = bone_heads(arm)
    scene = reset(25)
    hips = import_song(song, loop_bars="2", root_motion="hips")
    assert "Root" not in hips.data.bones
    for frame in frames:
        scene.frame_set(frame)
        on_hips = bone_heads(hips)
        worst = max((on_hips[n] - with_root[frame][n]).length for n in on_hips)
        assert worst < 1e-3, f"frame {frame}: a bone {worst} m from where the root's loop has it"


def test_bones_match_the_modules_joints(extension, song, dance):
    reset(25)
    arm = import_song(song)
    joints = dance.joints
    worst = 0.0
    for k in sorted({0, 1, dance.frames // 3, dance.frames // 2, dance.frames - 1}):
        bpy.context.scene.frame_set(k)
        for j, (bone, local) in enumerate(dance.markers):
            # The importer keeps each node's own axes as its bone's (the
            # BLENDER heuristic), so a point in the bone's frame carries over.
            pose = arm.matrix_world @ arm.pose.bones[bone].matrix
            ours = pose @ Vector(local)
            error = (ours - blender_point(joints[k, j])).length
            worst = max(worst, error)
            assert error < TOLERANCE, f"frame {k}, joint {j} on {bone}: {error * 100:.2f} cm off"
    print(f"largest joint difference {worst * 1000:.3f} mm")


def render(scene, frame, path):
    scene.frame_set(frame)
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(path))
    pixels = np.array(image.pixels[:]).reshape(image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels


def test_render_shows_the_dance(extension, song, dance, artefacts):
    scene = reset(25)
    import_song(song)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0, -5.5, 0.9)
    camera.rotation_euler = (math.radians(90), 0, 0)
    scene.camera = camera
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y = 160, 240
    scene.render.resolution_percentage = 100
    mid = (scene.frame_start + scene.frame_end) // 2
    beat = round(60.0 / dance.tempo * 25)
    a = render(scene, mid, artefacts / "dance-mid.png")
    b = render(scene, mid + beat, artefacts / "dance-mid-plus-a-beat.png")
    print(f"renders in {artefacts}")
    figure = a[..., 3] > 0.5
    share = figure.mean()
    print(f"the figure covers {share:.1%} of the frame")
    assert 0.02 < share < 0.5, share
    changed = (np.abs(a - b).max(axis=2) > 0.1).sum()
    print(f"{changed} pixels differ a beat apart")
    assert changed > 0.005 * a.shape[0] * a.shape[1], changed


def rig_armature(source, rename, offset):
    """A copy of the dance armature's rest pose with each bone renamed by
    ``rename`` (our name to the rig's), 10 % taller, with Blender's default
    bone rolls (so its bones' frames differ from the source's), standing at
    ``offset``."""
    scene = bpy.context.scene
    obj = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    for bone in sorted(source.data.bones, key=lambda b: len(b.parent_recursive)):
        edit = obj.data.edit_bones.new(rename(bone.name))
        edit.head = source.matrix_world @ bone.head_local * 1.1
        edit.tail = source.matrix_world @ bone.tail_local * 1.1
        if bone.parent:
            edit.parent = obj.data.edit_bones[rename(bone.parent.name)]
    bpy.ops.object.mode_set(mode="OBJECT")
    obj.location = offset
    return obj


def direction(obj, bone):
    pose = obj.pose.bones[bone]
    return ((obj.matrix_world @ pose.tail) - (obj.matrix_world @ pose.head)).normalized()


# How a generated Rigify rig's deform bones and a VRM humanoid name the
# bones of ours (the rigs as those tools make them, written out here so the
# test does not read the names from the code it checks).
RIGIFY_NAMES = {
    "Hips": "DEF-spine", "Spine": "DEF-spine.001", "Spine1": "DEF-spine.002",
    "Spine2": "DEF-spine.003", "Neck": "DEF-spine.004", "Head": "DEF-spine.006",
}
VRM_NAMES = {
    "Hips": "hips", "Spine": "spine", "Spine1": "chest", "Spine2": "upperChest",
    "Neck": "neck", "Head": "head",
}
for _side, _s in (("Left", "L"), ("Right", "R")):
    _l = _side.lower()
    for ours, rigify, vrm in (
        ("Shoulder", "shoulder", "Shoulder"), ("Arm", "upper_arm", "UpperArm"),
        ("ForeArm", "forearm", "LowerArm"), ("Hand", "hand", "Hand"),
        ("UpLeg", "thigh", "UpperLeg"), ("Leg", "shin", "LowerLeg"),
        ("Foot", "foot", "Foot"), ("ToeBase", "toe", "Toes"),
    ):
        RIGIFY_NAMES[f"{_side}{ours}"] = f"DEF-{rigify}.{_s}"
        VRM_NAMES[f"{_side}{ours}"] = f"{_l}{vrm}"


def rig_names(preset):
    """Our bone names to a rig's, for each preset of the transfer."""
    if preset == "MIXAMO":
        return lambda name: f"mixamorig:{name}"
    return {"RIGIFY": RIGIFY_NAMES, "VRM": VRM_NAMES}[preset].get


@pytest.mark.parametrize("preset", ["MIXAMO", "RIGIFY", "VRM"])
def test_transfer_to_a_rig(extension, song, preset):
    scene = reset(25)
    source = import_song(song, add_mesh=False)
    rename = rig_names(preset)
    target = rig_armature(source, rename, (1.5, 0, 0))
    bpy.context.view_layer.objects.active = target
    # The mapping is found by name alone: AUTO picks the preset.
    result = bpy.ops.pose.dance_transfer(preset="AUTO" if preset != "MIXAMO" else preset)
    assert result == {"FINISHED"}
    keys = action_keys(target.animation_data.action, target)
    assert keys[0] == scene.frame_start and keys[-1] == scene.frame_end
    hips, source_hips, arms = [], [], []
    worst = {"body": 0.0, "legs": 0.0}
    for frame in range(scene.frame_start, scene.frame_end + 1, 5):
        scene.frame_set(frame)
        hips.append(np.array(target.matrix_world @ target.pose.bones[rename("Hips")].head))
        source_hips.append(np.array(source.matrix_world @ source.pose.bones["Hips"].head))
        arms.append(np.array(direction(target, rename("LeftArm"))))
        for name in ("Spine", "LeftArm", "LeftForeArm", "RightArm", "Head", "RightUpLeg", "LeftLeg"):
            angle = direction(source, name).angle(direction(target, rename(name)))
            part = "legs" if "Leg" in name else "body"
            worst[part] = max(worst[part], angle)
    body, legs = (math.degrees(worst[k]) for k in ("body", "legs"))
    print(f"largest bone direction difference {body:.3f} degrees, legs {legs:.3f}")
    assert body < 1.0
    # The legs too, but for the core's hold of the feet on the rig's legs
    # (the ankle kept where it stood during a contact), which is not the
    # dance's own foot lock.
    assert legs < 5.0
    hips, source_hips, arms = np.array(hips), np.array(source_hips), np.array(arms)
    # The hips follow the dancer's, scaled to the rig's 10 % larger size.
    assert np.allclose(hips - hips[0], 1.1 * (source_hips - source_hips[0]), atol=1e-3)
    travel = np.linalg.norm(hips - hips[0], axis=1).max()
    swing = np.degrees(np.arccos(np.clip(arms @ arms[0], -1, 1))).max()
    print(f"hips travel {travel * 100:.2f} cm, left arm swings {swing:.2f} degrees")
    assert travel > TRAVEL, travel
    assert swing > SWING, swing


def test_transfer_reports_the_bones_it_could_not_map(extension, song, capfd):
    reset(25)
    source = import_song(song, add_mesh=False)
    toes = ("LeftToeBase", "RightToeBase")
    target = rig_armature(source, lambda name: f"mixamorig:{name}", (1.5, 0, 0))
    bpy.context.view_layer.objects.active = target
    bpy.ops.object.mode_set(mode="EDIT")
    for name in toes:
        target.data.edit_bones.remove(target.data.edit_bones[f"mixamorig:{name}"])
    bpy.ops.object.mode_set(mode="OBJECT")
    capfd.readouterr()
    assert bpy.ops.pose.dance_transfer() == {"FINISHED"}
    out = capfd.readouterr()
    assert "not mapped" in out.out + out.err and all(t in out.out + out.err for t in toes)
    # An armature with none of our names cannot take the dance.
    stranger = rig_armature(source, lambda name: f"bone_{name.lower()}_x", (-1.5, 0, 0))
    bpy.context.view_layer.objects.active = stranger
    with pytest.raises(RuntimeError, match="not a humanoid"):
        bpy.ops.pose.dance_transfer(source=source.name, preset="VRM")


def test_unreadable_song_is_an_error_and_changes_nothing(extension, tmp_path):
    scene = reset(24)
    bpy.ops.mesh.primitive_cube_add()
    broken = tmp_path / "broken.mp3"
    broken.write_bytes(b"ID3 this is not an mp3" * 10)

    def state():
        return (
            sorted(o.name for o in bpy.data.objects),
            len(bpy.data.actions),
            scene.frame_start,
            scene.frame_end,
            scene.render.fps,
            scene.sequence_editor is not None,
        )

    before = state()
    for options in ({}, {"use_scene_fps": False}):
        with pytest.raises(RuntimeError, match="broken.mp3"):
            bpy.ops.import_scene.dance_from_music(filepath=str(broken), **options)
        assert state() == before


def test_a_model_and_library_of_ones_own(extension, song, tmp_path):
    model = REPO / "assets" / "models" / "ae-mask-all.d2g"
    library = REPO / "assets" / "choreo" / "units.d2u"
    reset(25)
    built_in = import_song(song, seed=3)
    bpy.context.scene.frame_set(100)
    ours = [built_in.matrix_world @ b.head for b in built_in.pose.bones]
    reset(25)
    own = import_song(song, seed=3, model_file=str(model), library_file=str(library))
    bpy.context.scene.frame_set(100)
    theirs = [own.matrix_world @ b.head for b in own.pose.bones]
    assert max((a - b).length for a, b in zip(ours, theirs)) < 1e-6
    # A file of the wrong kind is the operator's error, and adds nothing.
    scene = reset(25)
    with pytest.raises(RuntimeError, match="not a dance2gltf unit library"):
        bpy.ops.import_scene.dance_from_music(filepath=str(song), library_file=str(model))
    assert not [o for o in scene.objects if o.type == "ARMATURE"]


def test_a_model_and_library_of_ones_own_dance_their_styles(extension, own_dances):
    files = {
        "model_file": str(own_dances / "own.d2g"),
        "library_file": str(own_dances / "own.d2u"),
    }
    scene = reset(25)
    arm = import_song(own_dances / "four.wav", style="foxtrot", **files)
    assert arm.animation_data.action is not None
    assert scene.frame_end - scene.frame_start > 400
    # The Style field offers what the files offer.
    operators = importlib.import_module(f"{extension}.operators")

    class Props:
        model_file, library_file, engine = files["model_file"], files["library_file"], "choreo"

    assert operators.style_search(Props, bpy.context, "") == ["auto", "foxtrot", "slow-waltz"]
    assert operators.style_search(Props, bpy.context, "fox") == ["foxtrot"]
    reset(25)
    with pytest.raises(RuntimeError, match="does not dance rumba"):
        bpy.ops.import_scene.dance_from_music(
            filepath=str(own_dances / "four.wav"), style="rumba", **files
        )
    assert not [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
