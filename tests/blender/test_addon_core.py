"""The extension's Blender-free core: frame bookkeeping, bone-name presets
and the retargeting rotations; and the tables it reads from the dance2gltf
module instead of keeping copies that could drift from the core."""

import ast
import importlib.util
import pathlib
import time

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "dance_addon_core", pathlib.Path(__file__).resolve().parents[2] / "blender_addon" / "core.py"
)
core = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(core)

OURS = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftArm", "LeftForeArm", "RightUpLeg", "RightToeBase"]


def test_frame_rate_and_range(d2g):
    assert core.dance_fps(d2g, 30.0, True) == 30
    assert core.dance_fps(d2g, 29.97, True) == 25
    assert core.dance_fps(d2g, 60.0, False) == 25
    assert core.frame_range(201, 25, 25) == (0, 200)
    assert core.frame_range(201, 25, 30) == (0, 240)
    assert core.sound_start_frame(2.0, 25) == -50


def test_presets_are_the_cores(d2g):
    mixamo = [f"mixamorig1:{b}" for b in OURS[:-1]]
    mapping, missing = core.map_bones(d2g, OURS, mixamo, "MIXAMO")
    assert mapping["LeftForeArm"] == "mixamorig1:LeftForeArm" and missing == ["RightToeBase"]
    assert core.map_bones(d2g, ["Hips"], ["mixamorigHips"], "MIXAMO")[0] == {"Hips": "mixamorigHips"}
    rigify = ["DEF-spine", "DEF-spine.001", "DEF-spine.006", "DEF-upper_arm.L", "DEF-upper_arm.L.001", "DEF-toe.R", "ORG-spine"]
    mapping, _ = core.map_bones(d2g, OURS, rigify, "AUTO")
    assert mapping == {"Hips": "DEF-spine", "Spine": "DEF-spine.001", "Head": "DEF-spine.006",
                       "LeftArm": "DEF-upper_arm.L", "RightToeBase": "DEF-toe.R"}
    vrm = ["hips", "spine", "chest", "upperChest", "neck", "head", "leftUpperArm", "leftLowerArm", "rightUpperLeg", "rightToes"]
    mapping, missing = core.map_bones(d2g, OURS, vrm, "AUTO")
    assert not missing and mapping["Spine2"] == "upperChest" and mapping["LeftForeArm"] == "leftLowerArm"
    # The menu offers every preset the core has, and only those.
    offered = [item[0] for item in core.preset_items(d2g)]
    assert offered == ["AUTO", *(name.upper() for name in d2g.BONE_PRESETS)]
    for name in d2g.BONE_PRESETS:
        assert d2g.map_bones(list(d2g.BONES), name)[0] == name
    assert d2g.map_bones(list(d2g.BONES))[1] == {b: b for b in d2g.BONES}
    with pytest.raises(ValueError, match="unknown bone-name preset"):
        d2g.map_bones(["Hips"], "nonesuch")


def test_file_browser_offers_every_format_the_core_decodes(d2g):
    offered = core.song_filter(d2g).split(";")
    for ext in d2g.SONG_EXTENSIONS:
        assert f"*.{ext.lower()}" in offered and f"*.{ext.upper()}" in offered
    assert {"m4a", "aac", "wav", "mp3", "flac", "ogg"} <= set(d2g.SONG_EXTENSIONS)
    assert [e for e, _, _ in core.engine_items(d2g)] == list(d2g.ENGINES)


def _literals(tree):
    """Every constant string and number in a parsed module, and every tuple
    or list of them (as a tuple)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, (str, int, float)):
            found.add(node.value)
        elif isinstance(node, (ast.Tuple, ast.List)) and all(isinstance(e, ast.Constant) for e in node.elts):
            found.add(tuple(e.value for e in node.elts))
    return found


def test_the_add_on_keeps_no_copy_of_the_cores_tables(d2g):
    """No source file of the add-on holds a song extension, the frame-rate
    list, an engine's or a preset's description or a rig bone name of a
    preset's table: those come from the module."""
    addon = pathlib.Path(__file__).resolve().parents[2] / "blender_addon"
    rig_names = {"DEF-spine", "DEF-upper_arm.L", "leftUpperArm", "upperChest", "mixamorig", "LowerBack"}
    for path in addon.glob("*.py"):
        if path.name == "build.py":
            continue
        found = _literals(ast.parse(path.read_text()))
        copies = (
            {e for ext in d2g.SONG_EXTENSIONS for e in (ext, f".{ext}", f"*.{ext}")}
            | {tuple(d2g.FRAME_RATES), tuple(d2g.SONG_EXTENSIONS)}
            | {d2g.ENGINE_DESCRIPTIONS[e] for e in d2g.ENGINES}
            | set(d2g.BONE_PRESETS.values())
            | rig_names
        )
        assert not found & copies, f"{path.name} copies the core's {sorted(map(str, found & copies))}"


def rotation(axis, degrees):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k


def test_retarget_pose_turns_bones_as_the_source_does():
    rest = {"root": rotation([1, 0, 0], 90), "mid": rotation([0, 0, 1], 30), "tip": rotation([0, 1, 1], 45)}
    parents = {"root": None, "mid": "root", "tip": "mid"}
    delta = {"a": rotation([0, 0, 1], 20), "c": rotation([1, 1, 0], 50)}
    mapping = {"a": "root", "c": "tip"}
    basis = core.retarget_pose(delta, rest, parents, mapping)
    # Forward kinematics of the keyed bases gives the wanted world rotations.
    posed = {}
    for bone, parent in parents.items():
        inherited = rest[bone] if parent is None else posed[parent] @ rest[parent].T @ rest[bone]
        posed[bone] = inherited @ basis[bone]
    assert np.allclose(posed["root"], delta["a"] @ rest["root"])
    assert np.allclose(posed["tip"], delta["c"] @ rest["tip"])
    assert np.allclose(basis["mid"], np.eye(3))


def test_matrix_to_quaternion():
    for axis, degrees in (([1, 0, 0], 170), ([0, 1, 0], 179), ([0, 0, 1], 200), ([1, 2, 3], 10)):
        w, x, y, z = core.matrix_to_quat_wxyz(rotation(axis, degrees))
        back = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        assert np.allclose(back, rotation(axis, degrees))


def test_dance_job_runs_in_the_background(d2g, song):
    job = core.DanceJob(str(song), style="waltz", seed=1, fps=30)
    while not job.done:
        time.sleep(0.01)
    assert job.error is None and job.dance.style == "waltz" and job.dance.fps == 30
    stages = len(d2g.STAGES)
    assert job.fraction == (stages - 1) / stages and job.stage == d2g.STAGES[-1]
    broken = core.DanceJob(str(song.with_name("missing.wav")))
    while not broken.done:
        time.sleep(0.01)
    assert isinstance(broken.error, FileNotFoundError) and broken.dance is None


def test_own_files_keep_the_built_in_ones_for_empty_paths():
    assert core.own_files("", "") == {}
    assert core.own_files("/m.d2g", "") == {"model": "/m.d2g"}
    assert core.own_files("", "/u.d2u") == {"library": "/u.d2u"}
