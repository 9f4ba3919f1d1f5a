"""Blender (pip's bpy 5.0.1) imports our .glb with its glTF
importer and our .bvh with its BVH importer, and every bone's world-space head
is within 1 cm of our forward kinematics at sampled frames."""

import bpy
import pytest
from mathutils import Vector

TOLERANCE = 0.01  # metres


def sampled_frames(count):
    return sorted({0, 1, count // 3, count // 2, (2 * count) // 3, count - 1})


def blender_point(p):
    """glTF / BVH axes (+Y up, metres) to Blender's (+Z up): (x, -z, y)."""
    return Vector((p[0], -p[2], p[1]))


def reset(fps):
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.render.fps = fps
    bpy.context.scene.render.fps_base = 1.0


def armature_object():
    armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    assert len(armatures) == 1, [o.name for o in bpy.context.scene.objects]
    return armatures[0]


def compare(arm, joints, frame_of):
    names = joints["bones"]
    frames = joints["frames"]
    worst = 0.0
    for k in sampled_frames(len(frames)):
        bpy.context.scene.frame_set(frame_of(k))
        for name, ours in zip(names, frames[k]):
            bone = arm.pose.bones.get(name)
            assert bone is not None, f"bone {name} missing; have {list(arm.pose.bones.keys())}"
            head = arm.matrix_world @ bone.head
            error = (head - blender_point(ours)).length
            worst = max(worst, error)
            assert error < TOLERANCE, f"frame {k}, {name}: {error * 100:.2f} cm off"
    return worst


@pytest.mark.parametrize("fps", [25, 60])
def test_gltf_import_matches_forward_kinematics(export, fps):
    path, joints = export("glb", fps)
    assert joints["fps"] == fps
    reset(fps)
    result = bpy.ops.import_scene.gltf(filepath=str(path), bone_heuristic="BLENDER")
    assert result == {"FINISHED"}
    arm = armature_object()
    assert len(arm.data.bones) == len(joints["bones"])
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH" and o.find_armature() is arm]
    assert meshes, "the mannequin is skinned to the armature"
    # Each bone's tail lies on its node's +Y, towards its child.
    spine = arm.data.bones["Spine"]
    assert (spine.tail_local - spine.head_local).normalized().z > 0.99
    worst = compare(arm, joints, lambda k: k)
    print(f"glTF at {fps} fps: largest bone head difference {worst * 1000:.4f} mm")


@pytest.mark.parametrize("fps", [25, 60])
def test_bvh_import_matches_forward_kinematics(export, fps):
    path, joints = export("bvh", fps)
    reset(24)
    result = bpy.ops.import_anim.bvh(
        filepath=str(path),
        global_scale=0.01,
        update_scene_fps=True,
        axis_forward="-Z",
        axis_up="Y",
    )
    assert result == {"FINISHED"}
    assert bpy.context.scene.render.fps == fps
    arm = armature_object()
    assert len(arm.data.bones) == len(joints["bones"])
    # BVH frame k is Blender frame 1 + k.
    worst = compare(arm, joints, lambda k: 1 + k)
    print(f"BVH at {fps} fps: largest bone head difference {worst * 1000:.4f} mm")


@pytest.mark.parametrize("fps", [25, 60])
def test_locked_feet_stay_within_a_centimetre_over_every_contact(export, fps):
    """The importer keeps each foot node's extras as
    the pose bone's custom properties; over every contact they name, the
    held bone's head (the foot's for the heel, the toe's for the toe) stays
    within 1 cm of where it is over that contact."""
    path, joints = export("glb", fps)
    reset(fps)
    assert bpy.ops.import_scene.gltf(filepath=str(path), bone_heuristic="BLENDER") == {"FINISHED"}
    arm = armature_object()
    scene = bpy.context.scene
    held, worst = 0, 0.0
    for side in ("Left", "Right"):
        contacts = arm.pose.bones[f"{side}Foot"]["contacts"]
        for part, bone in (("heel", f"{side}Foot"), ("toe", f"{side}ToeBase")):
            ranges = [tuple(r) for r in contacts[part]]
            for first, last in ranges:
                assert 0 <= first <= last < len(joints["frames"]), (part, first, last)
                heads = []
                for k in range(first, last + 1):
                    scene.frame_set(k)
                    heads.append((arm.matrix_world @ arm.pose.bones[bone].head).copy())
                mean = sum(heads, Vector()) / len(heads)
                for k, head in zip(range(first, last + 1), heads):
                    drift = (head - mean).length
                    worst = max(worst, drift)
                    assert drift < TOLERANCE, f"{bone}, frame {k}: {drift * 100:.2f} cm from its place"
                held += len(heads)
    assert held > 100, f"only {held} foot-frames in contacts"
    print(f"glTF at {fps} fps: {held} foot-frames held, largest drift {worst * 1000:.2f} mm")


@pytest.mark.parametrize(
    "args",
    [[], ["--loop", "2", "--root-motion", "root"], ["--root-motion", "in-place"]],
    ids=["plain", "loop-root", "in-place"],
)
def test_game_files_import_without_a_warning(binary, song, tmp_path, capfd, args):
    """The files for games (a loop with a root bone, a dance in place)
    import as the plain dance does: one armature, nothing said but what
    the importer always says."""
    import subprocess

    path = tmp_path / "game.glb"
    subprocess.run([str(binary), str(song), "-q", "-o", str(path), *args], check=True)
    reset(25)
    capfd.readouterr()
    assert bpy.ops.import_scene.gltf(filepath=str(path), bone_heuristic="BLENDER") == {"FINISHED"}
    said = capfd.readouterr()
    told = [
        line
        for line in (said.out + said.err).splitlines()
        if "warning" in line.lower() or "error" in line.lower()
    ]
    assert not told, told
    arm = armature_object()
    assert ("Root" in arm.data.bones) == ("root" in args)
    assert len(arm.data.bones) == 22 + ("root" in args)
