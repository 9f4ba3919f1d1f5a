"""The "Dance" sidebar panel of the 3D viewport and the settings it keeps
on the scene."""

import bpy
import dance2gltf
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from .operators import (
    ENGINE_ITEMS,
    LOOP_ITEMS,
    LOOP_START_DESCRIPTION,
    PRESET_ITEMS,
    ROOT_MOTION_ITEMS,
    STYLE_DESCRIPTION,
    style_search,
)


class DanceSettings(bpy.types.PropertyGroup):
    """What the panel's buttons pass to the operators."""

    song: StringProperty(name="Song", subtype="FILE_PATH")
    style: StringProperty(
        name="Style", description=STYLE_DESCRIPTION, default="auto", search=style_search
    )
    seed: IntProperty(name="Seed", min=0)
    engine: EnumProperty(name="Engine", items=ENGINE_ITEMS, default=dance2gltf.DEFAULT_ENGINE)
    use_scene_fps: BoolProperty(name="Use Scene Frame Rate", default=True)
    add_mesh: BoolProperty(name="Add Mannequin", default=True)
    foot_lock: BoolProperty(name="Lock Feet", default=True)
    model_file: StringProperty(name="Model File", subtype="FILE_PATH")
    library_file: StringProperty(name="Unit Library", subtype="FILE_PATH")
    loop_bars: EnumProperty(name="Loop", items=LOOP_ITEMS, default="0")
    loop_start: FloatProperty(
        name="Loop Start", description=LOOP_START_DESCRIPTION, min=0.0, unit="TIME_ABSOLUTE"
    )
    root_motion: EnumProperty(name="Root Motion", items=ROOT_MOTION_ITEMS, default="hips")
    source: PointerProperty(
        name="Dance", type=bpy.types.Object, poll=lambda self, obj: obj.type == "ARMATURE"
    )
    preset: EnumProperty(name="Bone Names", items=PRESET_ITEMS, default="AUTO")


class VIEW3D_PT_dance(bpy.types.Panel):
    """Dance from a song, and transfer a dance to the active armature."""

    bl_label = "Dance"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Dance"

    def draw(self, context):
        settings = context.scene.dance_settings
        layout = self.layout
        layout.prop(settings, "song")
        layout.prop(settings, "style")
        layout.prop(settings, "seed")
        layout.prop(settings, "engine")
        layout.prop(settings, "use_scene_fps")
        layout.prop(settings, "add_mesh")
        layout.prop(settings, "foot_lock")
        layout.prop(settings, "model_file")
        layout.prop(settings, "library_file")
        layout.prop(settings, "loop_bars")
        row = layout.row()
        row.enabled = settings.loop_bars != "0"
        row.prop(settings, "loop_start")
        layout.prop(settings, "root_motion")
        row = layout.row()
        row.enabled = bool(settings.song)
        op = row.operator("import_scene.dance_from_music", text="Dance", icon="SOUND")
        op.filepath = bpy.path.abspath(settings.song)
        op.style = settings.style
        op.seed = settings.seed
        op.engine = settings.engine
        op.use_scene_fps = settings.use_scene_fps
        op.add_mesh = settings.add_mesh
        op.foot_lock = settings.foot_lock
        op.model_file = settings.model_file
        op.library_file = settings.library_file
        op.loop_bars = settings.loop_bars
        op.loop_start = settings.loop_start
        op.root_motion = settings.root_motion
        layout.separator()
        layout.label(text="Transfer to the active armature")
        layout.prop(settings, "source")
        layout.prop(settings, "preset")
        op = layout.operator("pose.dance_transfer", icon="ARMATURE_DATA")
        op.source = settings.source.name if settings.source else ""
        op.preset = settings.preset


class VIEW3D_PT_dance_bars(bpy.types.Panel):
    """The active dance's bars: each with the captured bar it dances, and
    the buttons that dance some again or mirror one."""

    bl_label = "Bars"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Dance"
    bl_parent_id = "VIEW3D_PT_dance"

    def draw(self, context):
        from . import core, scene

        layout = self.layout
        source = scene.dance_source(context.active_object)
        plan = source.get(scene.PLAN_PROPERTY) if source is not None else None
        if plan is None:
            layout.label(text="Select a dance's armature (not a loop)")
            return
        row = layout.row(align=True)
        row.operator("pose.dance_bars_again", icon="FILE_REFRESH")
        row.operator("pose.dance_mirror_bar", icon="MOD_MIRROR")
        current = core.bars_to_dance(
            [(m.name, m.frame, False) for m in context.scene.timeline_markers],
            context.scene.frame_current,
        )
        column = layout.column(align=True)
        for bar in core.plan_bars(dance2gltf, plan):
            text = f"{bar['bar']}: {bar['source']} bar {bar['source_bar']}"
            if bar["mirrored"]:
                text += " (mirrored)"
            icon = "PLAY" if str(bar["bar"]) == current else "BLANK1"
            column.label(text=text, icon=icon)


classes = (DanceSettings, VIEW3D_PT_dance, VIEW3D_PT_dance_bars)
