"""Dance from Music: a Blender extension over the dance2gltf Python module.

File > Import > Dance from Music turns a song into a dancing armature (with
its action, the frame range and the song in the sequencer); the "Dance"
sidebar panel does the same and transfers a dance onto another armature.
The work is in ``core`` (no Blender) and ``scene`` (bpy); this module only
registers.
"""

import bpy

from . import operators, panel

classes = operators.classes + panel.classes


def menu_import(self, context):
    """The File > Import menu entry."""
    self.layout.operator(
        operators.DANCE_OT_import_song.bl_idname,
        text="Dance from Music (.wav/.mp3/.flac/.ogg)",
    )


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.dance_settings = bpy.props.PointerProperty(type=panel.DanceSettings)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    del bpy.types.Scene.dance_settings
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
