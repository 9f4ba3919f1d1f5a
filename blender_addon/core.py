"""Blender-free helpers: dancing a song in the background, and from a
dance to what the Blender layer puts in the scene (frame range, sound
offset, bone mappings, the rotations a retargeted armature is keyed with).

Matrices are 3x3 numpy arrays acting on column vectors.
"""

import os
import re
import threading

import numpy as np

#: The dance's frame rates (``dance2gltf.FRAME_RATES``).
FRAME_RATES = (24, 25, 30, 60)

#: Extensions the importer offers.
SONG_EXTENSIONS = (".wav", ".mp3", ".flac", ".ogg")

# Our bones (Mixamo names) to a rig's names, per preset. Mixamo is matched
# on the part after any prefix instead (see ``map_bones``).
_RIGIFY = {
    "Hips": "DEF-spine", "Spine": "DEF-spine.001", "Spine1": "DEF-spine.002",
    "Spine2": "DEF-spine.003", "Neck": "DEF-spine.004", "Head": "DEF-spine.006",
}
_VRM = {
    "Hips": "hips", "Spine": "spine", "Spine1": "chest", "Spine2": "upperChest",
    "Neck": "neck", "Head": "head",
}
for _side, _s in (("Left", "L"), ("Right", "R")):
    _l = _side.lower()
    _RIGIFY.update({
        f"{_side}Shoulder": f"DEF-shoulder.{_s}", f"{_side}Arm": f"DEF-upper_arm.{_s}",
        f"{_side}ForeArm": f"DEF-forearm.{_s}", f"{_side}Hand": f"DEF-hand.{_s}",
        f"{_side}UpLeg": f"DEF-thigh.{_s}", f"{_side}Leg": f"DEF-shin.{_s}",
        f"{_side}Foot": f"DEF-foot.{_s}", f"{_side}ToeBase": f"DEF-toe.{_s}",
    })
    _VRM.update({
        f"{_side}Shoulder": f"{_l}Shoulder", f"{_side}Arm": f"{_l}UpperArm",
        f"{_side}ForeArm": f"{_l}LowerArm", f"{_side}Hand": f"{_l}Hand",
        f"{_side}UpLeg": f"{_l}UpperLeg", f"{_side}Leg": f"{_l}LowerLeg",
        f"{_side}Foot": f"{_l}Foot", f"{_side}ToeBase": f"{_l}Toes",
    })

#: The bone-name presets of the transfer operator.
PRESETS = ("AUTO", "MIXAMO", "RIGIFY", "VRM")


def dance_fps(scene_fps, use_scene_fps):
    """The frame rate to dance at: the scene's when asked and supported,
    else the model's 25."""
    rounded = round(scene_fps)
    if use_scene_fps and rounded in FRAME_RATES and abs(scene_fps - rounded) < 1e-6:
        return rounded
    return 25


def own_files(model, library):
    """The ``synthesize`` options for a model file and a unit library of
    one's own: an empty path keeps the built-in one."""
    return {name: path for name, path in (("model", model), ("library", library)) if path}


#: What ``offered_styles`` has answered, by files (with their change times)
#: and engine.
_OFFERED = {}


def _stamp(path):
    """A file's path with its change time, or None for none (or missing)."""
    if not path:
        return None
    try:
        return (path, os.stat(path).st_mtime_ns)
    except OSError:
        return (path, None)


def offered_styles(module, model="", library="", engine="choreo"):
    """``auto`` and the styles ``module.styles`` says the model and library
    (empty: the built-in ones) offer with ``engine``; files that cannot be
    read offer the built-in styles, and dancing reports why. Kept per file
    version, as the interface asks on every redraw."""
    key = (_stamp(model), _stamp(library), engine)
    if key not in _OFFERED:
        try:
            styles = list(module.styles(engine=engine, **own_files(model, library)))
        except Exception:
            styles = list(module.STYLES)
        _OFFERED[key] = ["auto", *styles]
    return _OFFERED[key]


def frame_range(frames, dance_fps, scene_fps):
    """First and last scene frame of a dance of ``frames`` frames at
    ``dance_fps`` played in a scene at ``scene_fps`` (frame 0 is t = 0)."""
    return 0, round((frames - 1) / dance_fps * scene_fps)


def sound_start_frame(start_seconds, scene_fps):
    """The scene frame the song's strip starts at so that the song is at
    ``start_seconds`` on frame 0."""
    return -round(start_seconds * scene_fps)


def _mixamo_stem(name):
    """A Mixamo bone name without its prefix: ``mixamorig:Hips``,
    ``mixamorig1:Hips``, ``Character_Hips`` and ``mixamorigHips`` give
    ``Hips``."""
    stem = re.split(r"[:|]", name)[-1]
    return re.sub(r"^(mixamorig\d*_?|.*_)", "", stem)


def map_bones(ours, theirs, preset="AUTO"):
    """Maps our bone names onto a rig's: returns ({ours: theirs}, [ours not
    mapped]). ``preset`` is one of ``PRESETS``; AUTO picks the one that maps
    the most bones."""
    if preset == "AUTO":
        results = [map_bones(ours, theirs, p) for p in PRESETS[1:]]
        return max(results, key=lambda r: len(r[0]))
    if preset == "MIXAMO":
        stems = {}
        for name in theirs:
            stems.setdefault(_mixamo_stem(name), name)
        wanted = {b: stems.get(b) for b in ours}
    else:
        table = _RIGIFY if preset == "RIGIFY" else _VRM
        lower = {name.lower(): name for name in theirs}
        wanted = {b: lower.get(table[b].lower()) for b in ours}
    mapping = {b: t for b, t in wanted.items() if t is not None}
    return mapping, [b for b in ours if b not in mapping]


def retarget_pose(source_delta, target_rest, target_parents, mapping):
    """The rotation each target bone is keyed with (relative to its rest
    pose, in its own frame) so that every mapped bone turns in the world as
    its source bone does.

    ``source_delta``: {source bone: its world rotation now times the
    inverse of its world rotation at rest}; ``target_rest``: {target bone:
    its rest rotation in the armature}; ``target_parents``: {target bone:
    parent or None}, parents before children; ``mapping``: {source bone:
    target bone}. Returns {target bone: basis rotation matrix}.
    """
    delta = {t: source_delta[s] for s, t in mapping.items()}
    posed, basis = {}, {}
    for bone, parent in target_parents.items():
        rest = target_rest[bone]
        # Where the bone's frame would be if it kept its rest pose relative
        # to its (posed) parent.
        if parent is None:
            inherited = rest
        else:
            inherited = posed[parent] @ target_rest[parent].T @ rest
        posed[bone] = delta[bone] @ rest if bone in delta else inherited
        basis[bone] = inherited.T @ posed[bone]
    return basis


def matrix_to_quat_wxyz(m):
    """A rotation matrix as a (w, x, y, z) quaternion, as Blender keys it."""
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    q = np.array(q)
    return q / np.linalg.norm(q)


def root_location(offset, rest, scale):
    """The location a root bone is keyed with (in its rest frame) for the
    source root's move ``offset`` from its rest position (in the target's
    armature space), scaled by ``scale`` (target size over source size)."""
    return rest.T @ (np.asarray(offset, dtype=float) * scale)


class DanceJob:
    """``dance2gltf.synthesize`` in a background thread (the module
    releases the GIL while it works), with its progress, for a modal
    operator to poll. A cancelled job's thread runs on to the end of the
    dance and its result is dropped."""

    def __init__(self, path, **options):
        import dance2gltf

        self.fraction = 0.0
        self.stage = "starting"
        self.dance = None
        self.error = None
        self._thread = threading.Thread(
            target=self._run, args=(dance2gltf, path, options), daemon=True
        )
        self._thread.start()

    def _run(self, module, path, options):
        try:
            self.dance = module.synthesize(path, progress=self._progress, **options)
        except Exception as e:  # handed to the operator, which reports it
            self.error = e

    def _progress(self, index, count, label):
        self.fraction = index / count
        self.stage = label

    @property
    def done(self):
        """True once the dance is made or has failed."""
        return not self._thread.is_alive()
