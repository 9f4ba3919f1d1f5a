extends SceneTree

# Plays each imported file's animation and prints, as one JSON line a file,
# its animations (name, length, loop) and its skeleton's bones' global
# positions at the asked times. The cases come from res://cases.json: a list
# of {"file", "animation", "times"}. A pose is read two frames after the
# seek (in the frame of the seek itself the skeleton is not posed yet).

var cases = []
var at = -1
var scene = null
var player = null
var skeleton = null
var times = []
var poses = []
var waited = 0

func _init():
	var f = File.new()
	f.open("res://cases.json", File.READ)
	cases = parse_json(f.get_as_text())
	f.close()

func find(node, kind):
	if node.is_class(kind):
		return node
	for child in node.get_children():
		var found = find(child, kind)
		if found != null:
			return found
	return null

func next_case():
	if scene != null:
		scene.queue_free()
	at += 1
	if at >= cases.size():
		quit()
		return
	var case = cases[at]
	var packed = load("res://" + case["file"])
	if packed == null:
		case["error"] = "not imported"
		print("probe: ", to_json(case))
		scene = null
		next_case()
		return
	scene = packed.instance()
	get_root().add_child(scene)
	player = find(scene, "AnimationPlayer")
	skeleton = find(scene, "Skeleton")
	if player == null or skeleton == null:
		case["error"] = "no AnimationPlayer or no Skeleton"
		print("probe: ", to_json(case))
		next_case()
		return
	times = case["times"]
	poses = []
	var animations = []
	for name in player.get_animation_list():
		var a = player.get_animation(name)
		animations.append({"name": name, "length": a.length, "loop": a.loop})
	case["animations"] = animations
	player.play(case["animation"])
	player.playback_speed = 0
	player.seek(times[0], true)
	waited = 0

func _idle(_delta):
	if at < 0 or (at < cases.size() and waited >= 2):
		if at >= 0:
			var bones = {}
			for i in skeleton.get_bone_count():
				var p = (skeleton.global_transform * skeleton.get_bone_global_pose(i)).origin
				bones[skeleton.get_bone_name(i)] = [p.x, p.y, p.z]
			poses.append(bones)
			if poses.size() < times.size():
				player.seek(times[poses.size()], true)
				waited = 0
				return false
			var case = cases[at]
			case["poses"] = poses
			print("probe: ", to_json(case))
		next_case()
	else:
		waited += 1
	return false
