"""`dance2gltf import-capture` reads what Blender's own BVH exporter writes:
a Mixamo-named armature (about 1.75 m, Z up, metres) animated for 2 s at
30 fps is exported with `bpy.ops.export_anim.bvh` at its default settings,
imported beside a generated song, and the imported joints that are bone
heads (shoulders, elbows, wrists, hips, knees, ankles) are compared with
Blender's evaluated bone heads at the same instants (k / 25 s), in the
dataset's convention (cm, +Y up, X negated)."""

import json
import math
import subprocess
import wave

import bpy
from mathutils import Quaternion, Vector

FPS = 30
FRAMES = 61  # 2 s
PREFIX = "mixamorig:"
TOLERANCE_CM = 1.0

# Bone: (parent, head, tail, connected), Blender axes: +Z up, the dancer
# facing -Y, so the dancer's left is +X.
BONES = {
    "Hips": (None, (0, 0, 1.00), (0, 0, 1.10), False),
    "Spine": ("Hips", (0, 0, 1.10), (0, 0, 1.22), True),
    "Spine1": ("Spine", (0, 0, 1.22), (0, 0, 1.34), True),
    "Spine2": ("Spine1", (0, 0, 1.34), (0, 0, 1.46), True),
    "Neck": ("Spine2", (0, 0, 1.46), (0, 0, 1.55), True),
    "Head": ("Neck", (0, 0, 1.55), (0, 0, 1.75), True),
}
for side, s in (("Left", 1), ("Right", -1)):
    BONES.update({
        f"{side}Shoulder": ("Spine2", (s * 0.03, 0, 1.42), (s * 0.17, 0, 1.42), False),
        f"{side}Arm": (f"{side}Shoulder", (s * 0.17, 0, 1.42), (s * 0.45, 0, 1.42), True),
        f"{side}ForeArm": (f"{side}Arm", (s * 0.45, 0, 1.42), (s * 0.70, 0, 1.42), True),
        f"{side}Hand": (f"{side}ForeArm", (s * 0.70, 0, 1.42), (s * 0.80, 0, 1.42), True),
        f"{side}UpLeg": ("Hips", (s * 0.10, 0, 1.00), (s * 0.10, 0, 0.55), False),
        f"{side}Leg": (f"{side}UpLeg", (s * 0.10, 0, 0.55), (s * 0.10, 0.01, 0.10), True),
        f"{side}Foot": (f"{side}Leg", (s * 0.10, 0.01, 0.10), (s * 0.10, -0.12, 0.03), True),
        f"{side}ToeBase": (f"{side}Foot", (s * 0.10, -0.12, 0.03), (s * 0.10, -0.20, 0.0), True),
    })

# Joint index in the dataset's 23 points -> the bone whose head it is.
HEAD_JOINTS = {
    3: "LeftArm", 4: "LeftForeArm", 5: "LeftHand", 7: "LeftUpLeg", 8: "LeftLeg", 9: "LeftFoot",
    12: "RightArm", 13: "RightForeArm", 14: "RightHand", 16: "RightUpLeg", 17: "RightLeg",
    18: "RightFoot",
}


def dataset_point(p):
    """Blender's axes (+Z up, metres) to the dataset's: cm, +Y up, X negated."""
    return Vector((-p.x, p.z, -p.y)) * 100.0


def build_armature():
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    scene.render.fps_base = 1.0
    scene.frame_start, scene.frame_end = 1, FRAMES
    data = bpy.data.armatures.new("Armature")
    arm = bpy.data.objects.new("Armature", data)
    scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    arm.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    for name, (parent, head, tail, connected) in BONES.items():
        bone = data.edit_bones.new(PREFIX + name)
        bone.head, bone.tail = Vector(head), Vector(tail)
        if parent:
            bone.parent = data.edit_bones[PREFIX + parent]
            bone.use_connect = connected
    bpy.ops.object.mode_set(mode="OBJECT")
    return arm


def animate(arm):
    """Turns of the spine, arms and legs and a travelling, bobbing root."""
    turns = {
        "Spine": ((1, 0, 0), 0.25), "Spine1": ((0, 1, 0), 0.3), "Spine2": ((0, 0, 1), 0.2),
        "LeftArm": ((0, 1, 0), 0.8), "RightArm": ((1, 0, 0), -0.7),
        "LeftForeArm": ((0, 0, 1), 1.0), "RightForeArm": ((0, 0, 1), -0.9),
        "LeftHand": ((1, 0, 0), 0.5), "Neck": ((1, 0, 0), 0.2), "Head": ((0, 1, 0), 0.3),
        "LeftUpLeg": ((1, 0, 0), 0.6), "RightUpLeg": ((1, 0, 0), -0.5),
        "LeftLeg": ((1, 0, 0), -0.9), "RightLeg": ((1, 0, 0), -0.6),
        "LeftFoot": ((1, 0, 0), 0.4), "Hips": ((0, 0, 1), 0.6),
    }
    for frame in range(1, FRAMES + 1, 10):
        phase = math.sin(2 * math.pi * (frame - 1) / (FRAMES - 1))
        for name, (axis, angle) in turns.items():
            pb = arm.pose.bones[PREFIX + name]
            pb.rotation_mode = "QUATERNION"
            pb.rotation_quaternion = Quaternion(axis, angle * phase)
            pb.keyframe_insert("rotation_quaternion", frame=frame)
        hips = arm.pose.bones[PREFIX + "Hips"]
        hips.location = Vector((0.3 * phase, 0.2 * (frame - 1) / FRAMES, 0.05 * phase))
        hips.keyframe_insert("location", frame=frame)


def write_song(path, seconds):
    rate = 22050
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        samples = bytearray()
        for i in range(int(seconds * rate)):
            v = int(8000 * math.sin(2 * math.pi * 440 * i / rate))
            samples += v.to_bytes(2, "little", signed=True)
        w.writeframes(bytes(samples))


def test_blender_bvh_export_imports_onto_blenders_bone_heads(binary, tmp_path):
    import addon_utils  # only importable once bpy is

    addon_utils.enable("io_anim_bvh", default_set=True)
    arm = build_armature()
    animate(arm)
    captures = tmp_path / "captures"
    captures.mkdir()
    bvh = captures / "blender_take.bvh"
    bpy.context.view_layer.objects.active = arm
    result = bpy.ops.export_anim.bvh(filepath=str(bvh), frame_start=1, frame_end=FRAMES)
    assert result == {"FINISHED"}
    text = bvh.read_text()
    assert "ROOT mixamorig:Hips" in text
    assert "CHANNELS 6" in text.split("JOINT mixamorig:LeftUpLeg")[1].split("\n")[3], (
        "Blender writes 6 channels on unconnected joints")
    write_song(captures / "blender_take.wav", 4.0)
    (captures / "blender_take.json").write_text(json.dumps({"style": "waltz"}))

    out = tmp_path / "dataset"
    run = subprocess.run([str(binary), "import-capture", str(captures), "-o", str(out)],
                         capture_output=True, text=True)
    print(run.stdout, run.stderr)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Mixamo names, unit m, Z up, 1.75 m tall" in run.stdout, run.stdout
    skeletons = json.loads((out / "blender_take" / "skeletons.json").read_text())
    config = json.loads((out / "blender_take" / "config.json").read_text())
    expected_frames = int((FRAMES - 1) / FPS * 25 + 1e-6) + 1
    assert skeletons["length"] == expected_frames == len(skeletons["skeletons"])
    assert config == {"start_position": 0, "end_position": expected_frames, "style": "waltz",
                      "beats_per_bar": 3}

    scene = bpy.context.scene
    errors = []
    for k in range(expected_frames):
        # k / 25 s is Blender frame 1 + k * 30 / 25, between whole frames.
        at = 1 + k * FPS / 25
        whole = math.floor(at)
        scene.frame_set(whole, subframe=at - whole)
        centre = Vector(skeletons["center"][k])
        for joint, bone in HEAD_JOINTS.items():
            ours = centre + Vector(skeletons["skeletons"][k][joint])
            head = arm.matrix_world @ arm.pose.bones[PREFIX + bone].head
            errors.append((ours - dataset_point(head)).length)
    mean = sum(errors) / len(errors)
    print(f"Blender BVH export -> import-capture: {len(errors)} bone heads over "
          f"{expected_frames} frames, mean {mean:.3f} cm, max {max(errors):.3f} cm")
    assert mean <= TOLERANCE_CM, f"mean {mean:.3f} cm"


def test_a_standing_rig_gets_its_heels_on_its_floor(binary, tmp_path):
    """The heels, which no bone marks, are placed by rule: on a Mixamo rig
    standing on its toes' floor they land at about the toes' height, behind
    the ankles."""
    import addon_utils

    addon_utils.enable("io_anim_bvh", default_set=True)
    arm = build_armature()
    captures = tmp_path / "captures"
    captures.mkdir()
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.export_anim.bvh(filepath=str(captures / "rest.bvh"), frame_start=1,
                                   frame_end=5) == {"FINISHED"}
    write_song(captures / "rest.wav", 2.0)
    out = tmp_path / "dataset"
    run = subprocess.run([str(binary), "import-capture", str(captures), "-o", str(out),
                          "--style", "waltz"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    skeletons = json.loads((out / "rest" / "skeletons.json").read_text())
    centre = Vector(skeletons["center"][0])
    points = [centre + Vector(p) for p in skeletons["skeletons"][0]]
    for ankle, heel, toe in ((9, 10, 11), (18, 19, 20)):
        drop = points[heel].y - points[toe].y
        print(f"heel {drop:+.1f} cm above the toe, {points[ankle].y - points[heel].y:.1f} cm "
              f"below the ankle")
        assert abs(drop) < 3.0, f"heel {drop:+.1f} cm from the toe's height"
        forward = points[toe] - points[ankle]
        forward.y = 0.0
        behind = forward.normalized().dot(points[heel] - points[ankle])
        assert behind < -2.0, f"heel {behind:.1f} cm forward of the ankle"
