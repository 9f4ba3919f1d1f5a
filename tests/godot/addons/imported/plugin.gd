tool
extends EditorPlugin

# The editor imports every file of the project when it opens it; once its
# file system is no longer scanning, this quits it (Godot 3.2's own
# `--editor --quit` hangs on the way out).

var frames = 0


func _process(_delta):
	frames += 1
	if frames > 10 and not get_editor_interface().get_resource_filesystem().is_scanning():
		get_tree().quit()
