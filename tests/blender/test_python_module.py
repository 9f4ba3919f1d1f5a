"""The dance2gltf Python module (the wheel the extension bundles): features,
dances, file writers, the GIL released while it works, and every error an
ordinary Python exception."""

import threading
import wave
import time

import numpy as np
import pytest

from conftest import REPO, SONG_BPM, SONG_SECONDS


def test_analyze_gives_the_features(d2g, song):
    a = d2g.analyze(str(song))
    frames = a["mfcc"].shape[0]
    assert abs(frames - SONG_SECONDS * 25) <= 2
    shapes = {"mfcc": 20, "mfcc_delta": 20, "chroma": 12, "tempogram": 384, "temporal": 3}
    for name, cols in shapes.items():
        assert a[name].shape == (frames, cols), name
        assert a[name].dtype == np.float32
        assert np.isfinite(a[name]).all()
    assert a["onset"].shape == (frames,)
    assert abs(a["tempo"] - SONG_BPM) < 3, a["tempo"]
    beats = a["beats"]
    assert beats.dtype == np.int64 and len(beats) >= SONG_SECONDS * SONG_BPM / 60 - 3
    assert np.all(np.diff(beats) > 0) and beats[-1] < frames
    assert a["fps"] == 25 and abs(a["duration"] - SONG_SECONDS) < 0.01


def test_synthesize_gives_a_dance(d2g, dance):
    assert dance.fps == 25
    frames = dance.frames
    assert abs(frames - SONG_SECONDS * 25) <= 2
    assert dance.joints.shape == (frames, 21, 3) and dance.joints.dtype == np.float32
    assert dance.rotations.shape == (frames, 22, 4)
    assert np.allclose(np.linalg.norm(dance.rotations, axis=2), 1, atol=1e-4)
    assert dance.root_positions.shape == (frames, 3)
    assert len(dance.bone_names) == 22 and dance.bone_names[0] == "Hips"
    assert dance.parents[0] is None and all(p < i for i, p in enumerate(dance.parents) if p is not None)
    assert len(dance.markers) == 21
    assert dance.style in d2g.STYLES
    assert abs(dance.tempo - SONG_BPM) < 3
    assert abs(dance.duration - SONG_SECONDS) < 0.01
    # A standing figure: the head well above the toes, in metres, +Y up.
    head_height = dance.joints[:, :2, 1].mean() - dance.joints[:, [11, 20], 1].mean()
    assert 1.2 < head_height < 2.0, head_height


def test_options(d2g, song, dance):
    again = d2g.synthesize(str(song), seed=0)
    assert np.array_equal(again.joints, dance.joints), "the same seed gives the same dance"
    fast = d2g.synthesize(str(song), style="tango", seed=3, fps=30, start=1.0, duration=4.0)
    assert fast.style == "tango" and fast.fps == 30 and fast.start == 1.0
    assert abs(fast.frames - 4.0 * 30) <= 3


def test_feet_are_locked_unless_asked_not_to(d2g, song, dance):
    contacts = dance.contacts
    assert set(contacts) == {"left", "right"}
    held = 0
    for side in contacts.values():
        assert set(side) == {"heel", "toe"}
        for first, last in side["heel"] + side["toe"]:
            assert 0 <= first <= last < dance.frames
            held += last - first + 1
    assert held > 0
    free = d2g.synthesize(str(song), foot_lock=False)
    assert free.contacts is None
    # Only the legs move differently; the hips come down by at most 5 mm.
    legs = [i for i, name in enumerate(dance.bone_names) if name.endswith(("UpLeg", "Leg", "Foot", "ToeBase"))]
    others = [i for i in range(len(dance.bone_names)) if i not in legs]
    assert np.allclose(free.rotations[:, others], dance.rotations[:, others], atol=1e-6)
    assert not np.allclose(free.rotations[:, legs], dance.rotations[:, legs], atol=1e-4)
    drop = free.root_positions - dance.root_positions
    assert np.abs(drop[:, [0, 2]]).max() < 1e-6 and (drop[:, 1] > -1e-6).all() and drop[:, 1].max() <= 0.005 + 1e-6


def test_engines(d2g, song, dance):
    # The default is the choreography; the model's own dance differs from it.
    assert dance.engine == "choreo"
    model = d2g.synthesize(str(song), seed=0, engine="model")
    assert model.engine == "model" and model.frames == dance.frames
    assert not np.allclose(model.joints, dance.joints)
    assert "choreo" in repr(dance)
    # Other seeds give other choreographies (a short song has few bars, so
    # one seed in a few may pick the same ones).
    differ = [
        np.abs(d2g.synthesize(str(song), seed=seed).joints - dance.joints).mean() > 0.05
        for seed in (1, 2, 3, 4)
    ]
    assert sum(differ) >= 3, differ


def test_progress_and_the_gil_is_released(d2g, song):
    stages = []
    ticks = 0
    worker = threading.Thread(
        target=lambda: d2g.synthesize(str(song), progress=lambda i, n, label: stages.append((i, n, label)))
    )
    started = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.005)
    took = time.perf_counter() - started
    assert [s[0] for s in stages] == [0, 1, 2, 3] and all(s[1] == 4 for s in stages)
    assert [s[2] for s in stages] == list(d2g.STAGES)
    # With the GIL held this thread could not tick while Rust works.
    assert ticks > 0.25 * took / 0.005, (ticks, took)


def test_save_gltf_bvh_and_html(dance, tmp_path):
    glb = tmp_path / "dance.glb"
    dance.save_gltf(str(glb))
    assert glb.read_bytes()[:4] == b"glTF"
    gltf = tmp_path / "dance.gltf"
    dance.save_gltf(gltf)
    assert (tmp_path / "dance.bin").is_file()
    bvh = tmp_path / "dance.bvh"
    dance.save_bvh(bvh)
    assert bvh.read_text().startswith("HIERARCHY")
    page = tmp_path / "dance.html"
    dance.save_html(page)
    html = page.read_text()
    assert html.startswith("<!doctype html>") and 'id="d2g-model"' in html and 'id="d2g-song"' in html
    files = dance.render(str(page))
    assert [name for name, _ in files] == [str(page)] and files[0][1] == page.read_bytes()


def test_errors_are_ordinary_exceptions(d2g, song, dance, tmp_path):
    broken = tmp_path / "broken.wav"
    broken.write_bytes(b"RIFF\x10\x00\x00\x00WAVEnot really audio at all")
    short = tmp_path / "short.wav"
    short.write_bytes(b"")
    cases = [
        (FileNotFoundError, lambda: d2g.synthesize(str(tmp_path / "missing.wav"))),
        (FileNotFoundError, lambda: d2g.analyze(tmp_path / "missing.mp3")),
        (ValueError, lambda: d2g.synthesize(str(broken))),
        (ValueError, lambda: d2g.analyze(str(broken))),
        (ValueError, lambda: d2g.synthesize(str(short))),
        (IsADirectoryError, lambda: d2g.synthesize(str(tmp_path))),
        (ValueError, lambda: d2g.synthesize(str(song), style="disco")),
        (ValueError, lambda: d2g.synthesize(str(song), fps=23)),
        (ValueError, lambda: d2g.synthesize(str(song), seed=-1)),
        (ValueError, lambda: d2g.synthesize(str(song), engine="disco")),
        (ValueError, lambda: d2g.synthesize(str(song), start=100.0)),
        (ValueError, lambda: d2g.synthesize(str(song), duration=-1.0)),
        (ValueError, lambda: dance.save_gltf(str(tmp_path / "dance.txt"))),
        (ValueError, lambda: dance.save_bvh(str(tmp_path / "dance.glb"))),
        (ValueError, lambda: dance.save_html(str(tmp_path / "dance.glb"))),
        (ValueError, lambda: dance.save_gltf(str(tmp_path / "dance.html"))),
        (OSError, lambda: dance.save_html(str(tmp_path / "no" / "dir.html"))),
        (OSError, lambda: dance.save_gltf(str(tmp_path / "no" / "such" / "dir.glb"))),
        (OSError, lambda: dance.save_bvh(str(tmp_path / "no" / "dir.bvh"))),
    ]
    for expected, call in cases:
        try:
            call()
        except BaseException as e:  # a PanicException is a BaseException
            assert isinstance(e, expected), f"{type(e).__name__}: {e}"
            assert str(e), "the message says what is wrong"
        else:
            pytest.fail(f"no {expected.__name__} raised")


def test_model_and_library_files(d2g, song, dance, tmp_path):
    model = str(REPO / "assets" / "models" / "ae-mask-all.d2g")
    library = str(REPO / "assets" / "choreo" / "units.d2u")
    # The shipped files dance as the built-in model and library do.
    own = d2g.synthesize(str(song), fps=25, model=model, library=library)
    np.testing.assert_array_equal(own.joints, dance.joints)
    with pytest.raises(FileNotFoundError, match="missing.d2g"):
        d2g.synthesize(str(song), model=str(tmp_path / "missing.d2g"))
    with pytest.raises(ValueError, match="not a dance2gltf model file"):
        d2g.synthesize(str(song), model=library)
    with pytest.raises(ValueError, match="not a dance2gltf unit library"):
        d2g.synthesize(str(song), library=model)


def test_a_model_and_library_of_ones_own_offer_their_styles(d2g, own_dances, tmp_path):
    files = {"model": str(own_dances / "own.d2g"), "library": str(own_dances / "own.d2u")}
    assert d2g.styles(**files) == ["foxtrot", "slow-waltz"]
    assert d2g.styles(engine="model", model=files["model"]) == ["foxtrot", "slow-waltz"]
    assert d2g.styles() == list(d2g.STYLES)
    dance = d2g.synthesize(str(own_dances / "four.wav"), style="foxtrot", seed=2, **files)
    assert dance.style == "foxtrot" and dance.frames > 400
    assert np.isfinite(dance.joints).all()
    # Auto picks among the offered styles by the song's metre.
    auto = d2g.synthesize(str(own_dances / "three.wav"), **files)
    assert auto.style == "slow-waltz", auto.style_reason
    out = tmp_path / "foxtrot.glb"
    dance.save_gltf(str(out))
    assert out.stat().st_size > 10_000
    with pytest.raises(ValueError, match="does not dance waltz"):
        d2g.synthesize(str(own_dances / "four.wav"), style="waltz", **files)
    with pytest.raises(ValueError, match="build-library --model"):
        d2g.synthesize(str(own_dances / "four.wav"), style="foxtrot", model=files["model"])


def test_a_changed_model_file_is_read_again(d2g, own_dances, tmp_path):
    import shutil

    model = tmp_path / "mine.d2g"
    shutil.copy(own_dances / "own.d2g", model)
    assert d2g.styles(model=str(model), engine="model") == ["foxtrot", "slow-waltz"]
    assert d2g.styles(model=str(model), engine="model") == ["foxtrot", "slow-waltz"]
    shutil.copy(REPO / "assets" / "models" / "ae-mask-all.d2g", model)
    assert d2g.styles(model=str(model), engine="model") == list(d2g.STYLES)
    model.unlink()
    with pytest.raises(FileNotFoundError):
        d2g.styles(model=str(model), engine="model")


def test_a_loop_for_games_and_where_its_travel_goes(d2g, song, tmp_path):
    assert list(d2g.LOOP_BARS) == [2, 4, 8, 16, 32]
    assert list(d2g.ROOT_MOTIONS) == ["hips", "root", "in-place"]
    assert set(d2g.ROOT_MOTION_DESCRIPTIONS) == set(d2g.ROOT_MOTIONS)
    looped = d2g.synthesize(str(song), loop=2, root_motion="root", clip_name="Club Idle-loop")
    loop = looped.loop
    assert loop["bars"] == 2 and loop["first_bar"] >= 1
    # Two bars of four beats at the song's tempo.
    assert loop["seconds"] == pytest.approx(2 * 4 * 60 / looped.dance_tempo, rel=0.05)
    assert looped.clip_name == "Club Idle-loop"
    # The loop ends on its first frame.
    assert np.allclose(looped.joints[0], looped.joints[-1], atol=1e-5)
    looped.save_loop_music(str(tmp_path / "loop.wav"))
    with wave.open(str(tmp_path / "loop.wav")) as w:
        assert w.getframerate() == 22050 and w.getnchannels() == 1
        assert w.getnframes() == pytest.approx(loop["seconds"] * 22050, abs=1)
    looped.save_gltf(str(tmp_path / "loop.glb"))
    # A root bone cannot go in a BVH file; a dance that is no loop has no
    # loop's music.
    with pytest.raises(ValueError, match="root bone"):
        looped.save_bvh(str(tmp_path / "loop.bvh"))
    assert not (tmp_path / "loop.bvh").exists()
    plain = d2g.synthesize(str(song))
    assert plain.loop is None and plain.clip_name.startswith("tune - ")
    with pytest.raises(ValueError, match="no loop"):
        plain.save_loop_music(str(tmp_path / "plain.wav"))
    with pytest.raises(ValueError, match="2, 4, 8, 16 or 32"):
        d2g.synthesize(str(song), loop=3)
    with pytest.raises(ValueError, match="root_motion"):
        d2g.synthesize(str(song), root_motion="feet")


def test_a_plan_bar_by_bar(d2g, song, dance, tmp_path):
    import json

    plan = json.loads(dance.plan)
    assert plan["format"] == "dance2gltf plan" and plan["style"] == dance.style
    bars = plan["bars"]
    assert [b["bar"] for b in bars] == list(range(1, len(bars) + 1)) and len(bars) >= 3
    # The same plan, the same dance; the .glb carries it.
    again = d2g.synthesize(str(song), plan=dance.plan)
    assert np.array_equal(again.joints, dance.joints) and again.plan == dance.plan
    dance.save_gltf(str(tmp_path / "dance.glb"))
    assert d2g.read_plan(str(tmp_path / "dance.glb")) == dance.plan
    dance.save_plan(str(tmp_path / "plan.json"))
    assert (tmp_path / "plan.json").read_text() == dance.plan
    # Bar 2 danced again: a new unit there with the next seed, the others kept.
    redanced = d2g.synthesize(str(song), plan=dance.plan, again="2")
    new = json.loads(redanced.plan)["bars"]
    assert new[1]["unit"] != bars[1]["unit"] and new[1]["seed"] == 1
    assert [b for k, b in enumerate(new) if k != 1] == [b for k, b in enumerate(bars) if k != 1]
    changed = np.abs(redanced.joints - dance.joints).max(axis=(1, 2)) > 1e-5
    second = range(int(np.ceil(bars[1]["beats"][0])), int(np.ceil(bars[1]["beats"][-1])))
    assert changed[list(second)].mean() > 0.5
    kept = d2g.synthesize(str(song), plan=dance.plan, keep="1,3-%d" % len(bars), seed=1)
    assert kept.plan == redanced.plan
    with pytest.raises(ValueError, match="give plan too"):
        d2g.synthesize(str(song), again="2")
    with pytest.raises(ValueError, match="past the plan"):
        d2g.synthesize(str(song), plan=dance.plan, again="%d" % (len(bars) + 1))
    with pytest.raises(ValueError, match="not JSON"):
        d2g.synthesize(str(song), plan="{")
    with pytest.raises(ValueError, match="bar 2 of the plan: unit 99999"):
        broken = dict(plan, bars=[dict(b, unit=99999) if b["bar"] == 2 else b for b in bars])
        d2g.synthesize(str(song), plan=json.dumps(broken))
    with pytest.raises(FileNotFoundError):
        d2g.read_plan(str(tmp_path / "missing.json"))
