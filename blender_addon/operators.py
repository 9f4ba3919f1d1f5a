"""The add-on's operators: import a dance from a song, transfer a dance
onto another armature, and dance some of its bars again or mirrored."""

import bpy
import dance2gltf
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import core, scene

STYLE_DESCRIPTION = (
    "auto (from the music's rhythm; the report says how sure) or a style the model and unit "
    "library offer: the built-in waltz, tango, cha-cha and rumba, or your own"
)


def style_search(props, context, edit_text):
    """The styles the chosen model and library offer, for the Style field."""
    offered = core.offered_styles(
        dance2gltf, _path(props.model_file), _path(props.library_file), props.engine
    )
    return [s for s in offered if edit_text.lower() in s]

ENGINE_ITEMS = core.engine_items(dance2gltf)

LOOP_ITEMS = core.loop_items(dance2gltf)

ROOT_MOTION_ITEMS = core.root_motion_items(dance2gltf)

LOOP_START_DESCRIPTION = "Where in the song the loop starts (moved to the nearest downbeat)"

PRESET_ITEMS = core.preset_items(dance2gltf)


def _path(path):
    """A file path property as an absolute path ("" stays "")."""
    return bpy.path.abspath(path) if path else ""


class DANCE_OT_import_song(bpy.types.Operator, ImportHelper):
    """Dance to a song: a dancing armature with its action, the frame range
    and the song in the sequencer"""

    bl_idname = "import_scene.dance_from_music"
    bl_label = "Dance from Music"
    bl_options = {"REGISTER", "UNDO"}

    filter_glob: StringProperty(
        default=core.song_filter(dance2gltf), options={"HIDDEN"}
    )
    style: StringProperty(
        name="Style", description=STYLE_DESCRIPTION, default="auto", search=style_search
    )
    seed: IntProperty(name="Seed", description="The same seed gives the same dance", min=0)
    engine: EnumProperty(name="Engine", items=ENGINE_ITEMS, default=dance2gltf.DEFAULT_ENGINE)
    use_scene_fps: BoolProperty(
        name="Use Scene Frame Rate",
        description="Dance at the scene's frame rate ("
        + ", ".join(map(str, dance2gltf.FRAME_RATES))
        + "); otherwise at 25 and set the scene to it",
        default=True,
    )
    add_mesh: BoolProperty(name="Add Mannequin", description="Add the skinned mannequin mesh", default=True)
    foot_lock: BoolProperty(
        name="Lock Feet",
        description="Hold the feet in place while they stand on the floor",
        default=True,
    )
    model_file: StringProperty(
        name="Model File",
        description="A model of your own (dance2gltf train); empty: the built-in model",
        subtype="FILE_PATH",
    )
    library_file: StringProperty(
        name="Unit Library",
        description="A unit library of your own, built with that model "
        "(dance2gltf build-library); empty: the built-in library",
        subtype="FILE_PATH",
    )
    loop_bars: EnumProperty(name="Loop", items=LOOP_ITEMS, default="0")
    loop_start: FloatProperty(
        name="Loop Start", description=LOOP_START_DESCRIPTION, min=0.0, unit="TIME_ABSOLUTE"
    )
    root_motion: EnumProperty(name="Root Motion", items=ROOT_MOTION_ITEMS, default="hips")

    def invoke(self, context, event):
        if self.filepath:
            return self.execute(context)
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        fps = core.dance_fps(dance2gltf, scene.scene_fps(context.scene), self.use_scene_fps)
        options = {
            "style": self.style.strip() or "auto",
            "seed": self.seed,
            "fps": fps,
            "engine": self.engine,
            "foot_lock": self.foot_lock,
            **core.own_files(_path(self.model_file), _path(self.library_file)),
            **core.game_options(self.loop_bars, self.loop_start, self.root_motion),
        }
        self._recipe = core.recipe(self.filepath, options)
        if bpy.app.background or context.window is None:
            return self._run_now(context, options)
        return self._start(context, options)

    def _run_now(self, context, options):
        try:
            dance = dance2gltf.synthesize(self.filepath, **options)
        except Exception as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return self._finish(context, dance)

    def _finish(self, context, dance):
        if not self.use_scene_fps:
            scene.set_fps(context.scene, dance.fps)
        armature = scene.add_dance(context, dance, self.add_mesh, self._recipe)
        self.report({"INFO"}, core.dance_report(armature.name, dance))
        return {"FINISHED"}

    def _start(self, context, options):
        self._job = core.DanceJob(self.filepath, **options)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _stop(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.type == "ESC":
            self._stop(context)
            self.report({"INFO"}, "Dance from Music cancelled")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        job = self._job
        context.window_manager.progress_update(100 * job.fraction)
        context.workspace.status_text_set(f"Dance from Music: {job.stage} (Esc to cancel)")
        if not job.done:
            return {"PASS_THROUGH"}
        self._stop(context)
        if job.error is not None:
            self.report({"ERROR"}, str(job.error))
            return {"CANCELLED"}
        return self._finish(context, job.dance)


class DANCE_OT_transfer(bpy.types.Operator):
    """Put a dance armature's dance on the active armature, retargeted by
    dance2gltf's core as the command line's --character does (the dance as
    it was made: edits to its keys are not carried over)"""

    bl_idname = "pose.dance_transfer"
    bl_label = "Transfer Dance"
    bl_options = {"REGISTER", "UNDO"}

    source: StringProperty(
        name="Dance", description="The dance armature (default: the scene's only one)"
    )
    preset: EnumProperty(name="Bone Names", items=PRESET_ITEMS, default="AUTO")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "ARMATURE"

    def execute(self, context):
        target = context.active_object
        if self.source:
            source = bpy.data.objects.get(self.source)
        else:
            found = [a for a in scene.dance_armatures(context.scene) if a is not target]
            source = found[0] if len(found) == 1 else None
        if source is None or source is target or source.type != "ARMATURE":
            self.report({"ERROR"}, "Choose the dance armature to transfer from")
            return {"CANCELLED"}
        if not (source.animation_data and source.animation_data.action):
            self.report({"ERROR"}, f"{source.name} has no action")
            return {"CANCELLED"}
        try:
            missing = scene.transfer(context, source, target, self.preset)
        except ValueError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if missing:
            self.report({"WARNING"}, f"Bones not mapped onto {target.name}: {', '.join(missing)}")
        else:
            self.report({"INFO"}, f"Dance transferred onto {target.name}")
        return {"FINISHED"}


def _bars_dance(context):
    """The dance armature behind the active object that has a plan, or
    None."""
    source = scene.dance_source(context.active_object)
    return source if source is not None and scene.PLAN_PROPERTY in source else None


def _markers(context):
    """The scene's markers as (name, frame, selected)."""
    return [(m.name, m.frame, m.select) for m in context.scene.timeline_markers]


class _BarsOperator:
    """What Dance Bars Again and Mirror Bar share: the dance behind the
    active armature, the bars the markers choose, and the core's errors as
    reports."""

    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _bars_dance(context) is not None

    def execute(self, context):
        source = _bars_dance(context)
        bars = core.bars_to_dance(_markers(context), context.scene.frame_current)
        if bars is None:
            self.report({"ERROR"}, "No bar markers: dance the song again to get them")
            return {"CANCELLED"}
        try:
            done = self.change(context, source, bars)
        except ValueError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, done)
        return {"FINISHED"}


class DANCE_OT_bars_again(_BarsOperator, bpy.types.Operator):
    """Dance the bars between the selected bar markers (or the bar at the
    current frame) again: new captured bars there, the others kept, the
    joins blended anew; on the active armature, a character the dance was
    transferred onto included"""

    bl_idname = "pose.dance_bars_again"
    bl_label = "Dance Bars Again"

    def change(self, context, source, bars):
        scene.redance(context, source, source[scene.PLAN_PROPERTY], again=bars)
        return f"Bars {bars} danced again"


class DANCE_OT_mirror_bar(_BarsOperator, bpy.types.Operator):
    """Dance the bar at the current frame (or the first selected bar
    marker's) as its mirror image: left and right exchanged, its travel and
    turns mirrored; again to mirror it back"""

    bl_idname = "pose.dance_mirror_bar"
    bl_label = "Mirror Bar"

    def change(self, context, source, bars):
        bar = int(bars.split("-")[0])
        scene.redance(context, source, core.mirrored_plan(source[scene.PLAN_PROPERTY], bar))
        return f"Bar {bar} mirrored"


classes = (DANCE_OT_import_song, DANCE_OT_transfer, DANCE_OT_bars_again, DANCE_OT_mirror_bar)
