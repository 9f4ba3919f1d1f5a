"""Blender-free helpers: dancing a song in the background, and from a
dance to what the Blender layer puts in the scene (frame range, sound
offset, bone mappings, the rotations a retargeted armature is keyed with).

Matrices are 3x3 numpy arrays acting on column vectors.
"""

import os
import threading

import numpy as np

# The tables the core keeps (frame rates, song formats, engines, bone-name
# presets) are read from the dance2gltf module, never copied here: each
# helper takes the module, as the operators pass it.


def dance_fps(module, scene_fps, use_scene_fps):
    """The frame rate to dance at: the scene's when asked and one of
    ``module.FRAME_RATES``, else the model's 25."""
    rounded = round(scene_fps)
    if use_scene_fps and rounded in module.FRAME_RATES and abs(scene_fps - rounded) < 1e-6:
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


def offered_styles(module, model="", library="", engine=None):
    """``auto`` and the styles ``module.styles`` says the model and library
    (empty: the built-in ones) offer with ``engine`` (None: the default); files that cannot be
    read offer the built-in styles, and dancing reports why. Kept per file
    version, as the interface asks on every redraw."""
    engine = engine or module.DEFAULT_ENGINE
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


def song_filter(module):
    """The file browser's filter: every format the core decodes
    (``module.SONG_EXTENSIONS``), in lower and upper case."""
    extensions = [e for ext in module.SONG_EXTENSIONS for e in (ext.lower(), ext.upper())]
    return ";".join(f"*.{e}" for e in extensions)


def engine_items(module):
    """The engines as Blender enum items: (name, label, description)."""
    return [(e, e.capitalize(), module.ENGINE_DESCRIPTIONS[e]) for e in module.ENGINES]


def preset_items(module):
    """The bone-name presets as Blender enum items, ``AUTO`` first."""
    items = [("AUTO", "Auto", "The preset that maps the most bones")]
    return items + [(name.upper(), name, text) for name, text in module.BONE_PRESETS.items()]


def map_bones(module, ours, theirs, preset="AUTO"):
    """Maps our bone names onto a rig's with the core's presets
    (``module.map_bones``): returns ({ours: theirs}, [ours not mapped]) for
    the bones in ``ours``. ``preset`` is ``AUTO`` or one of
    ``module.BONE_PRESETS``, in any case."""
    _, mapping, _ = module.map_bones(list(theirs), preset.lower())
    found = {b: mapping[b] for b in ours if b in mapping}
    return found, [b for b in ours if b not in found]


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
