"""Obstacle shapes from Python: constructors, attributes, equality, pickling, repr, scenes, errors."""

import json
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import rnnik


def lifted(z: float) -> np.ndarray:
    pose = np.eye(4)
    pose[2, 3] = z
    return pose


def quarter_turn_x() -> np.ndarray:
    pose = np.eye(4)
    pose[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    return pose


def cube(size: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    vertices = np.array([[(i & 1), (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float) * size
    faces = np.array(
        [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
         [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]
    )
    return vertices, faces


def every_shape() -> list[rnnik.Obstacle]:
    vertices, faces = cube(0.5)
    return [
        rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.1, name="ball"),
        rnnik.Capsule(a=(0.0, 0.5, 0.0), b=(0.0, 0.5, 1.0), radius=0.05),
        rnnik.HalfSpace(point=(0.0, 0.0, -0.01), normal=(0.0, 0.0, 3.0), name="floor"),
        rnnik.Box(half_extents=(0.4, 0.6, 0.02), pose=lifted(0.3), name="table"),
        rnnik.Cylinder(radius=0.05, half_height=0.8, pose=quarter_turn_x(), name="pole"),
        rnnik.ConvexHull(points=vertices, pose=lifted(1.0), name="crate"),
        rnnik.TriMesh(vertices=vertices, faces=faces, pose=lifted(2.0), name="fixture"),
        rnnik.TriMesh(vertices=vertices[:3], faces=faces[:1], solid=False, name="sheet"),
    ]


def test_every_shape_is_an_obstacle_with_its_fields() -> None:
    shapes = every_shape()
    assert all(isinstance(s, rnnik.Obstacle) for s in shapes)
    assert [s.kind for s in shapes] == [
        "sphere", "capsule", "half_space", "box", "cylinder", "convex_hull", "trimesh", "trimesh"
    ]
    ball, capsule, floor, table, pole, crate, fixture, sheet = shapes
    assert ball.name == "ball" and capsule.name is None
    np.testing.assert_array_equal(ball.center, [0.6, 0.0, 0.5])
    assert ball.radius == 0.1
    np.testing.assert_array_equal(capsule.b, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(floor.normal, [0.0, 0.0, 1.0])  # normalised
    np.testing.assert_array_equal(table.half_extents, [0.4, 0.6, 0.02])
    np.testing.assert_array_equal(table.pose, lifted(0.3))
    assert table.pose.shape == (4, 4) and table.pose.dtype == np.float64
    np.testing.assert_allclose(pole.pose, quarter_turn_x(), atol=1e-15)
    assert (pole.radius, pole.half_height) == (0.05, 0.8)
    assert crate.points.shape == (8, 3)
    assert fixture.faces.dtype == np.int64 and fixture.faces.shape == (12, 3) and fixture.solid
    assert not sheet.solid
    np.testing.assert_array_equal(rnnik.Box((0.1, 0.1, 0.1)).pose, np.eye(4))


def test_clearances_pin_numbers() -> None:
    ball, capsule, floor, table, pole, crate, fixture, sheet = every_shape()
    assert ball.clearance((0.6, 0.0, 0.8), (0.6, 0.0, 0.8)) == pytest.approx(0.2, abs=1e-15)
    assert ball.clearance((0.6, 0.0, 0.5), (0.6, 0.0, 0.5), 0.01) == pytest.approx(-0.11, abs=1e-15)
    assert floor.clearance((0, 0, 0.5), (1, 0, 0.2), 0.02) == pytest.approx(0.19, abs=1e-15)
    assert table.clearance((0, 0, 0.5), (0, 0, 0.5)) == pytest.approx(0.18, abs=1e-7)
    # The pole's axis is its pose's z, turned a quarter about x onto -y.
    assert pole.clearance((0, -0.9, 0), (0, -0.9, 0)) == pytest.approx(0.1, abs=1e-9)
    assert pole.clearance((0.25, 0, 0), (0.25, 0, 0)) == pytest.approx(0.2, abs=1e-9)
    assert crate.clearance((0.25, 0.25, 1.7), (0.25, 0.25, 1.7)) == pytest.approx(0.2, abs=1e-7)
    assert fixture.clearance((0.25, 0.25, 2.2), (0.25, 0.25, 2.2)) == pytest.approx(-0.2, abs=1e-9)
    assert fixture.clearance((0.25, 0.25, 2.7), (0.25, 0.25, 2.9)) == pytest.approx(0.2, abs=1e-9)
    assert sheet.clearance((0.1, 0.1, -0.3), (0.1, 0.1, -0.3)) == pytest.approx(0.3, abs=1e-12)


def test_equality_hash_and_repr() -> None:
    a, b = every_shape(), every_shape()
    assert a == b
    assert len({*a, *b}) == len(a)
    assert rnnik.Sphere((0.3, 0.0, 0.8), 0.1) != rnnik.Sphere((0.3, 0.0, 0.8), 0.1, name="x")
    assert rnnik.Sphere((0, 0, 0), 0.1) != rnnik.Capsule((0, 0, 0), (0, 0, 0), 0.1)
    assert rnnik.Sphere((0, 0, 0), 0.1) != "sphere"
    assert repr(a[0]) == "Sphere(center=(0.6, 0.0, 0.5), radius=0.1, name='ball')"
    assert repr(rnnik.Sphere((0.3, 0, 0.8), 0.1)) == "Sphere(center=(0.3, 0.0, 0.8), radius=0.1)"
    assert repr(a[3]) == (
        "Box(half_extents=(0.4, 0.6, 0.02), pose=<position (0.0, 0.0, 0.3), "
        "quat_wxyz (1.0, 0.0, 0.0, 0.0)>, name='table')"
    )
    assert repr(a[6]) == (
        "TriMesh(vertices=<8 points>, faces=<12 triangles>, pose=<position (0.0, 0.0, 2.0), "
        "quat_wxyz (1.0, 0.0, 0.0, 0.0)>, solid=True, name='fixture')"
    )
    assert repr(rnnik.Box((0.1, 0.2, 0.3))) == "Box(half_extents=(0.1, 0.2, 0.3))"


def test_every_shape_pickles_to_an_equal_one() -> None:
    for shape in every_shape():
        again = pickle.loads(pickle.dumps(shape))
        assert type(again) is type(shape) and again == shape and repr(again) == repr(shape)
    scene = rnnik.Scene(every_shape())
    assert pickle.loads(pickle.dumps(scene)) == scene


def test_scene_json_round_trip_and_files(tmp_path: Path) -> None:
    scene = rnnik.Scene(obstacles=every_shape())
    assert len(scene) == 8 and scene.obstacles == every_shape()
    text = scene.to_json()
    assert '"format": "rnnik-scene"' in text and '"type": "box"' in text
    assert rnnik.Scene.from_json(text) == scene
    vertices, faces = cube()
    lines = [f"v {x} {y} {z}" for x, y, z in vertices] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    (tmp_path / "part.obj").write_text("\n".join(lines) + "\n")
    (tmp_path / "scene.json").write_text(
        '{"format": "rnnik-scene", "version": 1, "obstacles": ['
        '{"type": "trimesh", "name": "part", "file": "part.obj", "scale": 0.5},'
        '{"type": "box", "half_extents": [0.1, 0.1, 0.1], "pose": {"position": [1, 0, 0], "quat_wxyz": [1, 0, 0, 0]}}]}'
    )
    loaded = rnnik.load_scene(tmp_path / "scene.json")
    part, box = loaded.obstacles
    assert part.name == "part" and part.faces.shape == (12, 3)
    # The OBJ reader may renumber vertices (in order of first use): compare the sets.
    np.testing.assert_array_equal(np.unique(part.vertices, axis=0), np.unique(vertices * 0.5, axis=0))
    assert part.clearance((0.25, 0.25, 0.4), (0.25, 0.25, 0.4)) == pytest.approx(-0.1, abs=1e-9)
    np.testing.assert_array_equal(box.pose, [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    assert rnnik.Scene.from_json(loaded.to_json()) == loaded
    from_file = rnnik.TriMesh.from_file(tmp_path / "part.obj", scale=0.5, name="part")
    assert from_file == part
    with pytest.raises(rnnik.InputError, match=r"`file` cannot read .*missing.stl"):
        rnnik.TriMesh.from_file(tmp_path / "missing.stl")
    with pytest.raises(rnnik.InputError, match=r"obstacle 0 `part` \(trimesh\): `vertices` cannot be given together with `file`"):
        rnnik.Scene.from_json(loaded.to_json().replace('"vertices"', '"file": "x.stl", "vertices"'))


def test_solver_takes_any_obstacle() -> None:
    robot = rnnik.Robot.pa10()
    shapes = every_shape()[:6]
    solver = rnnik.Solver(robot, obstacles=shapes)
    assert solver.obstacles == shapes
    assert [type(o) for o in solver.obstacles] == [type(o) for o in shapes]
    assert "Box(half_extents=(0.4, 0.6, 0.02)" in repr(solver)
    again = pickle.loads(pickle.dumps(solver))
    assert again.obstacles == shapes
    q = np.radians([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0])
    np.testing.assert_array_equal(again.clearances(q), solver.clearances(q))
    # The clearances are the shapes' own, link by link.
    segments = robot.link_segments(q)
    expected = [s.clearance(a, b) for a, b in segments for s in shapes]
    np.testing.assert_allclose(solver.clearances(q), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: rnnik.Sphere((0, 0, 0), -1.0), r"`radius` = -1"),
        (lambda: rnnik.Sphere((1e300, 0, 0), 1.0, name="far"), r"obstacle `far` \(sphere\): `center`"),
        (lambda: rnnik.Capsule((0, 0, 0), (0, 0, 1), -0.1), r"\(capsule\): `radius` must be finite, >= 0"),
        (lambda: rnnik.HalfSpace((0, 0, 0), (0, 0, 0), name="wall"), r"`wall` \(half_space\): `normal` must be non-zero"),
        (lambda: rnnik.Box((0.1, 0.0, 0.1)), r"\(box\): `half_extents` must be finite, > 0"),
        (lambda: rnnik.Box((0.1, 0.1, 0.1), pose=np.eye(3)), r"`pose` must have shape \(4, 4\)"),
        (lambda: rnnik.Box((0.1, 0.1, 0.1), pose=2 * np.eye(4)), r"`pose`"),
        (lambda: rnnik.Cylinder(0.1, -1.0), r"\(cylinder\): `half_height`"),
        (lambda: rnnik.Cylinder(0.1, 0.2, pose=np.diag([1.0, 1.0, -1.0, 1.0])), r"reflection"),
        (lambda: rnnik.ConvexHull(np.eye(3)), r"\(convex_hull\): `points` 3 points do not span a volume"),
        (lambda: rnnik.TriMesh(np.eye(3), [[0, 1, 3]], solid=False), r"`faces` face 0 \[0, 1, 3\] indexes vertex 3"),
        (lambda: rnnik.TriMesh(np.eye(3), [[0, 1, 2]]), r"not closed .*solid=false"),
        (lambda: rnnik.TriMesh(np.eye(3), [[0, 1, 1.5]], solid=False), r"`faces` is invalid: 1.5 is not a vertex index"),
        (lambda: rnnik.TriMesh.from_file("mesh.ply"), r"neither an .stl nor an .obj"),
    ],
)
def test_bad_shapes_raise_input_error_naming_the_field(make, message: str) -> None:
    with pytest.raises(rnnik.InputError, match=message):
        make()


def test_obstacle_lists_and_scenes_refuse_what_is_not_an_obstacle() -> None:
    robot = rnnik.Robot.pa10()
    with pytest.raises(rnnik.InputError, match=r"`obstacles` is invalid: expected an iterable"):
        rnnik.Solver(robot, obstacles=5)  # type: ignore[arg-type]
    with pytest.raises(rnnik.InputError, match=r"`obstacles` is invalid: item 1 has type str"):
        rnnik.Solver(robot, obstacles=[rnnik.Sphere((0, 0, 0), 0.1), "box"])  # type: ignore[list-item]
    with pytest.raises(rnnik.InputError, match=r"`obstacles` is invalid: item 0 has type int"):
        rnnik.Scene([1])  # type: ignore[list-item]
    with pytest.raises(TypeError):
        rnnik.Obstacle()  # type: ignore[call-arg]


@pytest.mark.parametrize(
    "document, message",
    [
        ('{"type": "cone", "name": "hat"}', r"obstacle 0 `hat` \(obstacle\): `type` `cone` is not an obstacle type"),
        ('{"type": "box", "half_extent": [1, 1, 1]}', r"obstacle 0 \(box\): `half_extent` is not a field of a box"),
        ('{"type": "sphere", "center": [0, 0, 0]}', r"`radius` is missing"),
        ('{"type": "box", "half_extents": [1, 1, 1], "pose": {"quat_wxyz": [2, 0, 0, 0]}}', r"`pose.quat_wxyz` quaternion norm 2"),
    ],
)
def test_bad_scenes_name_the_obstacle_and_field(document: str, message: str) -> None:
    text = '{"format": "rnnik-scene", "version": 1, "obstacles": [' + document + "]}"
    with pytest.raises(rnnik.InputError, match=message):
        rnnik.Scene.from_json(text)


def test_bad_scene_documents() -> None:
    with pytest.raises(rnnik.InputError, match=r"invalid scene: not JSON"):
        rnnik.Scene.from_json("{")
    with pytest.raises(rnnik.InputError, match=r"`version` 7 is not one this build reads \(it reads 1\)"):
        rnnik.Scene.from_json('{"format": "rnnik-scene", "version": 7, "obstacles": []}')
    with pytest.raises(rnnik.InputError, match=r"cannot read"):
        rnnik.load_scene("no-such-scene.json")
    assert math.isinf(rnnik.Solver(rnnik.Robot.pa10()).solve((0.5, 0.0, 0.5), np.zeros(7)).min_clearance)


TETRAHEDRON_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def mesh_scene(file: str) -> str:
    return json.dumps({"format": "rnnik-scene", "version": 1, "obstacles": [{"type": "trimesh", "file": file}]})


def test_scene_mesh_files_stay_in_the_scene_folder_unless_allowed(tmp_path: Path) -> None:
    folder = tmp_path / "scene"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "part.obj").write_text(TETRAHEDRON_OBJ)
    outside = tmp_path / "secret.obj"
    outside.write_text(TETRAHEDRON_OBJ)
    (folder / "meshes" / "link.obj").symlink_to(outside)
    scene_file = folder / "scene.json"
    scene_file.write_text(mesh_scene("meshes/part.obj"))
    assert len(rnnik.load_scene(scene_file)) == 1
    # `..`, an absolute path and a link out of the folder were all followed before.
    for file in ["../secret.obj", str(outside), "meshes/link.obj"]:
        scene_file.write_text(mesh_scene(file))
        with pytest.raises(rnnik.InputError, match=r"`file` .* leads outside the scene's folder .*allow_outside"):
            rnnik.load_scene(scene_file)
        with pytest.raises(rnnik.InputError, match=r"leads outside the scene's folder"):
            rnnik.Scene.from_json(mesh_scene(file), base_dir=folder)
        assert len(rnnik.load_scene(scene_file, allow_outside=True)) == 1
        assert len(rnnik.Scene.from_json(mesh_scene(file), base_dir=folder, allow_outside=True)) == 1


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs the devices /dev/zero and /dev/urandom (Linux)")
def test_mesh_and_scene_files_must_be_regular_files(tmp_path: Path) -> None:
    # /dev/zero used to fill the memory and abort the process, /dev/urandom to read forever.
    for device in ["/dev/zero", "/dev/urandom"]:
        link = tmp_path / (Path(device).name + ".stl")
        link.symlink_to(device)
        with pytest.raises(rnnik.InputError, match=r"`file` cannot read .*not a regular file"):
            rnnik.TriMesh.from_file(link)
    (tmp_path / "zero.json").symlink_to("/dev/zero")
    with pytest.raises(rnnik.InputError, match=r"invalid scene: cannot read .*not a regular file"):
        rnnik.load_scene(tmp_path / "zero.json")
    (tmp_path / "folder.obj").mkdir()
    with pytest.raises(rnnik.InputError, match=r"it is a folder"):
        rnnik.TriMesh.from_file(tmp_path / "folder.obj")
    big = tmp_path / "big.stl"
    with big.open("wb") as f:
        f.truncate(256 * 1024 * 1024 + 1)  # sparse: no disk used
    with pytest.raises(rnnik.InputError, match=r"beyond the cap of 268435456 bytes \(256 MiB\)"):
        rnnik.TriMesh.from_file(big)
    # A link to a regular file is read.
    (tmp_path / "real.obj").write_text(TETRAHEDRON_OBJ)
    (tmp_path / "alias.obj").symlink_to(tmp_path / "real.obj")
    assert len(rnnik.TriMesh.from_file(tmp_path / "alias.obj").faces) == 4


def test_scene_text_with_a_byte_order_mark_and_plain_document_errors(tmp_path: Path) -> None:
    text = '{"format": "rnnik-scene", "version": 1, "obstacles": []}'
    assert len(rnnik.Scene.from_json("\ufeff" + text)) == 0
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert len(rnnik.load_scene(tmp_path / "bom.json")) == 0
    cases = [
        ('{"format": "rnnik-scene", "version": 1.0, "obstacles": []}', r"`version` must be the integer 1, got 1.0: write 1$"),
        ('{"format": "rnnik", "version": 1, "obstacles": []}', r'`format` must be "rnnik-scene", got "rnnik"$'),
        ('{"version": 1, "obstacles": []}', r'`format` must be "rnnik-scene", but it is missing$'),
        ('{"format": "rnnik-scene", "version": 1, "obstacles": 3}', r"`obstacles` must be a list, got 3$"),
    ]
    for document, message in cases:
        with pytest.raises(rnnik.InputError, match=message) as caught:
            rnnik.Scene.from_json(document)
        assert "Some(" not in str(caught.value) and "None" not in str(caught.value)


def every_kind() -> list[rnnik.Obstacle]:
    tetrahedron = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    return [
        rnnik.Sphere((0, 0, 0), 0.1),
        rnnik.Capsule((0, 0, 0), (1, 0, 0), 0.1),
        rnnik.HalfSpace((0, 0, 0), (0, 0, 1)),
        rnnik.Box((0.1, 0.1, 0.1)),
        rnnik.Cylinder(0.1, 0.2),
        rnnik.ConvexHull(tetrahedron),
        rnnik.TriMesh(tetrahedron, np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])),
    ]


@pytest.mark.parametrize("shape", every_kind(), ids=lambda s: s.kind)
def test_clearance_refuses_links_beyond_the_scale_of_shapes(shape: rnnik.Obstacle) -> None:
    # Boxes and hulls raised a PanicException from parry at 1e300; spheres returned NaN.
    for far in [1e300, -1e7, 1e6 * (1 + 1e-15)]:
        with pytest.raises(rnnik.InputError, match=r"`a` has the coordinate .*beyond \+-1e6 m"):
            shape.clearance((far, 0, 0), (0, 0, 1))
        with pytest.raises(rnnik.InputError, match=r"`b` has the coordinate"):
            shape.clearance((0, 0, 1), (0, 0, far))
    with pytest.raises(rnnik.InputError, match=r"`link_radius` = 1e300 is invalid: must be finite, >= 0 and <= 1e6"):
        shape.clearance((0, 0, 1), (0, 0, 2), 1e300)
    assert np.isfinite(shape.clearance((1e6, 0, 0), (0, 0, 1), 1e6))


def test_normals_radii_and_names_at_the_edges() -> None:
    # A normal of 1e300 or 1e-200 was refused as zero: its square over- or underflows.
    for scale in [1e300, 1e-200, 5e-324]:
        np.testing.assert_allclose(rnnik.HalfSpace((0, 0, 0), (0, scale, scale)).normal, [0, 0.5**0.5, 0.5**0.5], rtol=1e-15)
    with pytest.raises(rnnik.InputError, match=r"`normal` must be non-zero"):
        rnnik.HalfSpace((0, 0, 0), (0, 0, 0))
    # -0.0 is a zero radius (a point or a segment), stored as +0.0; any negative radius is refused.
    for shape in [rnnik.Sphere((0, 0, 0), -0.0), rnnik.Capsule((0, 0, 0), (1, 0, 0), -0.0)]:
        assert shape.radius == 0.0 and math.copysign(1.0, shape.radius) == 1.0
    assert rnnik.Sphere((0, 0, 0), -0.0) == rnnik.Sphere((0, 0, 0), 0.0)
    with pytest.raises(rnnik.InputError, match=r"`radius`"):
        rnnik.Sphere((0, 0, 0), -1e-300)
    # Boolean arrays are not rotations: [True, False, False, False] used to pass as the identity.
    with pytest.raises(rnnik.InputError, match=r"`pose` must be an array of real numbers: got an array of dtype bool"):
        rnnik.Box((0.1, 0.1, 0.1), pose=np.eye(4, dtype=bool))
    # An obstacle named like a link (or the base) made pair names ambiguous.
    robot = rnnik.Robot.pa10()
    for name in ["hand", "upper_arm", "base"]:
        with pytest.raises(rnnik.InputError, match=rf"obstacle 1 \(sphere\) is named `{name}`, as is a body of the robot"):
            rnnik.Solver(robot, obstacles=[rnnik.Sphere((1, 1, 1), 0.1), rnnik.Sphere((1, 1, 1), 0.1, name=name)])
    assert rnnik.Solver(robot, obstacles=[rnnik.Sphere((0.5, 0, 0.5), 0.1, name="table")]).pairs[0] == ("upper_arm", "table")
