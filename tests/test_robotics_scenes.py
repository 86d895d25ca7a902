"""Scene files: round trips and one clear error for each kind of bad file."""

import json

import numpy as np
import pytest

from robotics.planar2d.scene import (Circle, Corridor, LShape, Polygon, Rectangle, Scene, SceneError, Triangle, load_scene,
                             read_scene, scene_from_json, scene_spec, write_scene)


def every_type() -> Scene:
    return Scene((Circle((0.1, 0.2), 0.3), Rectangle((-1.0, -1.0), (-0.5, -0.7)),
                  Rectangle((0.5, -1.0), (1.0, -0.7), 30.0), LShape((-1.2, 0.5), (0.6, 0.5), 0.15, 45.0),
                  Corridor((0.7, 0.9), 1.0, 0.3, 0.1, 10.0), Triangle(((0, 1), (0.4, 1.2), (0.1, 1.4))),
                  Polygon(((-0.5, 0), (-0.2, 0.1), (-0.3, 0.4), (-0.6, 0.3)))), "all")


def test_json_round_trip(tmp_path):
    sc = every_type()
    p = write_scene(sc, tmp_path / "s.json")
    assert read_scene(p) == sc
    assert load_scene(scene_spec(str(p))) == sc  # the inline form stored in run configs
    assert load_scene("T1").name == "T1"


def test_issue_example_format(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"obstacles": [{"type": "circle", "center": [0, 0], "radius": 0.3},
                                           {"type": "rectangle", "min": [0.5, 0.5], "max": [1, 1]},
                                           {"type": "polygon", "vertices": [[-1, -1], [-0.5, -1], [-0.7, -0.6]]}]}))
    assert read_scene(p).kinds() == ["circle", "rectangle", "polygon"]


BAD = [
    ("not json {", "not valid JSON"),
    ("[1, 2]", "a scene is a JSON object"),
    ('{"obstacles": 3}', "\"obstacles\" must be a list"),
    ('{"obstacles": [], "walls": []}', "unknown keys ['walls']"),
    ('{"obstacles": [{"type": "blob"}]}', "obstacle 0 unknown type \"blob\""),
    ('{"obstacles": [{"center": [0, 0]}]}', "obstacle 0 unknown type null"),
    ('{"obstacles": [{"type": "circle", "center": [0, 0]}]}', "obstacle 0 (circle) missing \"radius\""),
    ('{"obstacles": [{"type": "circle", "center": [0, 0], "radius": -1}]}', "obstacle 0 (circle) radius must be > 0"),
    ('{"obstacles": [{"type": "circle", "center": [0], "radius": 1}]}', "center must be [x, y]"),
    ('{"obstacles": [{"type": "circle", "center": [0, "a"], "radius": 1}]}', "center must be a finite number"),
    ('{"obstacles": [{"type": "circle", "center": [0, 0], "radius": 1, "r": 2}]}', "unknown keys ['r']"),
    ('{"obstacles": [{"type": "rectangle", "min": [1, 0], "max": [0, 1]}]}', "min must be below max"),
    ('{"obstacles": [{"type": "polygon", "vertices": [[0, 0], [1, 0]]}]}', "at least 3 vertices"),
    ('{"obstacles": [{"type": "polygon", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}]}', "not simple"),
    ('{"obstacles": [{"type": "polygon", "vertices": [[0, 0], [1, 1], [2, 2]]}]}', "zero area"),
    ('{"obstacles": [{"type": "triangle", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}]}', "exactly 3 vertices"),
    ('{"obstacles": [{"type": "l_shape", "corner": [0, 0], "lengths": [0.1, 1], "thickness": 0.2}]}',
     "lengths must exceed the thickness"),
    ('{"obstacles": [{"type": "corridor", "center": [0, 0], "length": 1, "gap": 0, "wall": 0.1}]}',
     "must be > 0"),
]


@pytest.mark.parametrize("text,message", BAD)
def test_bad_scene_files_one_clear_error(tmp_path, text, message):
    p = tmp_path / "bad.json"
    p.write_text(text)
    with pytest.raises(SceneError) as e:
        read_scene(p)
    msg = str(e.value)
    assert message in msg and "\n" not in msg and str(p) in msg


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(SceneError, match="no such scene file"):
        read_scene(tmp_path / "nope.json")
    with pytest.raises(SceneError, match="is a directory"):
        read_scene(tmp_path)


def test_a_large_polygon_is_checked_and_the_limits_hold():
    # 8,000 vertices (the quadratic pair test it replaced took 30 s at 2,000); over the documented
    # limits the scene is refused with one line
    from robotics.planar2d.scene import MAX_OBSTACLES, MAX_VERTICES

    t = np.linspace(0, 2 * np.pi, 8000, endpoint=False)
    ring = np.c_[0.5 * np.cos(t), 0.5 * np.sin(t)]
    scene_from_json({"obstacles": [{"type": "polygon", "vertices": ring.tolist()}]})
    bent = ring.copy()
    bent[[10, 4000]] = bent[[4000, 10]]  # two far vertices swapped: edges cross
    with pytest.raises(SceneError, match="not simple"):
        scene_from_json({"obstacles": [{"type": "polygon", "vertices": bent.tolist()}]})
    t = np.linspace(0, 2 * np.pi, MAX_VERTICES + 1, endpoint=False)
    with pytest.raises(SceneError, match=f"at most {MAX_VERTICES} vertices"):
        scene_from_json({"obstacles": [{"type": "polygon", "vertices": np.c_[np.cos(t), np.sin(t)].tolist()}]})
    circles = [{"type": "circle", "center": [0, 0], "radius": 0.1}] * (MAX_OBSTACLES + 1)
    with pytest.raises(SceneError, match=f"at most {MAX_OBSTACLES} obstacles"):
        scene_from_json({"obstacles": circles})
