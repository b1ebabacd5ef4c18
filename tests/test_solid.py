"""The solid model: closed meshes placed by forward kinematics computed here by hand."""

import numpy as np
import pytest
from linkages import SPHERICAL_4R_DEG

from loopmodes.model.mechfile import load
from loopmodes.views.solid import (
    Box,
    SolidExtent,
    SolidStyle,
    body_poses,
    placed_parts,
    solid_model,
    solid_scale,
)

from independent import chain_frames, random_rrrrs

GENERAL = np.radians([60.0, 50.11445777, -129.88554223, 60.0])
FOLDED = np.array([0.0, -np.pi / 2, np.pi / 2, np.pi / 2])


def rows_of(mech):
    dh = mech.dh
    return list(zip(dh.alpha, dh.a, dh.d, strict=True))


def assert_closed(mesh):
    """Every directed edge once, its reverse once: a closed, consistently oriented surface."""
    v, f = mesh.vertices, mesh.faces
    assert v.ndim == 2 and v.shape[1] == 3 and np.all(np.isfinite(v))
    assert f.ndim == 2 and f.shape[1] == 3 and np.issubdtype(f.dtype, np.integer)
    assert f.min() >= 0 and f.max() < len(v)
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0]))
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    assert len(directed) == len(edges), f"{mesh.name}: an edge is used twice in one direction"
    assert all((b, a) in directed for a, b in directed), f"{mesh.name}: open or flipped"
    # Outward orientation: the enclosed volume (divergence theorem) is positive.
    volume = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
    assert volume > 0, mesh.name


def principal_axis(points):
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    return vt[0]


def distance_to_segment(points, p, q):
    d = q - p
    if d @ d == 0.0:
        return np.linalg.norm(points - p, axis=1)
    t = np.clip((points - p) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(points - (p + t[:, None] * d), axis=1)


@pytest.mark.parametrize("theta", [GENERAL, FOLDED], ids=["general", "folded"])
def test_meshes_closed_and_named(theta):
    mech = load("rrrrs-perpendicular")
    meshes = solid_model(mech, theta, frames=True)
    names = [m.name for m in meshes]
    for required in ["ground", "spherical"] + [f"joint{i}" for i in range(1, 5)]:
        assert required in names
    assert [m.name for m in meshes if m.kind == "link"] == ["link1", "link2", "link3", "link4"]
    assert sum(m.kind == "frame" for m in meshes) == 15  # 5 frames x 3 arrows
    for mesh in meshes:
        assert_closed(mesh)
        assert len(mesh.color) == 4 and all(0.0 <= c <= 1.0 for c in mesh.color)
    link_colors = {m.color for m in meshes if m.kind == "link"}
    assert len(link_colors) == 4
    ground = next(m for m in meshes if m.kind == "ground")
    assert ground.color not in link_colors


def check_placement(mech, theta, style):
    """Joint cylinders on Z_{i-1} at O_{i-1}; links along the D-H common normals."""
    scale = solid_scale(mech)
    rows = rows_of(mech)
    frames = chain_frames(rows, theta)
    meshes = {m.name: m for m in solid_model(mech, theta, style)}
    n = len(rows)
    for i in range(1, n + 1):
        o, z = frames[i - 1][:3, 3], frames[i - 1][:3, 2]
        joint = meshes[f"joint{i}"].vertices
        np.testing.assert_allclose(joint.mean(axis=0), o, atol=1e-12 * scale)
        assert abs(abs(principal_axis(joint) @ z) - 1.0) < 1e-12
        along = (joint - o) @ z
        np.testing.assert_allclose(np.ptp(along), 2 * style.joint_half_length * scale, rtol=1e-12)
        radial = np.linalg.norm((joint - o) - along[:, None] * z, axis=1)
        assert radial.max() == pytest.approx(style.joint_radius * scale, rel=1e-12)

    for i in range(1, n + 1):
        _, a, d = rows[i - 1]
        o_prev, z_prev = frames[i - 1][:3, 3], frames[i - 1][:3, 2]
        o_i = frames[i][:3, 3]
        h_prev = o_prev + d * z_prev  # H_{i-1}: O_{i-1} moved d_i along Z_{i-1}
        np.testing.assert_allclose(h_prev + a * frames[i][:3, 0], o_i, atol=1e-12)
        link = meshes[f"link{i}"].vertices
        rod = style.link_radius * scale * (1 + style.link_taper * n / 2)  # > every taper
        dist = np.minimum(
            distance_to_segment(link, o_prev, h_prev), distance_to_segment(link, h_prev, o_i)
        )
        assert dist.max() < rod
        # The link reaches both of its joint axes.
        for end in (o_prev, o_i):
            assert np.linalg.norm(link - end, axis=1).min() < rod

    ball = meshes["spherical"].vertices
    s = frames[-1][:3, 3]
    np.testing.assert_allclose(
        np.linalg.norm(ball - s, axis=1), style.ball_radius * scale, rtol=1e-12
    )


@pytest.mark.parametrize("theta", [GENERAL, FOLDED, np.array([np.pi / 4, 0.3, -1.2, np.pi / 4])])
def test_placement_perpendicular(theta):
    check_placement(load("rrrrs-perpendicular"), theta, SolidStyle())


def test_placement_random_architectures(rng):
    for _ in range(3):
        mech, _rows, pose = random_rrrrs(rng)
        check_placement(mech, pose, SolidStyle(segments=12))
        for mesh in solid_model(mech, pose, SolidStyle(segments=12), frames=True):
            assert_closed(mesh)


def test_zero_length_segments_skipped():
    # Perpendicular: link 1 has d_1 = 0, link 2 has a_2 = 0, link 3 has both, link 4 d_4 = 0.
    seg = 16
    meshes = {
        m.name: m
        for m in solid_model(load("rrrrs-perpendicular"), GENERAL, SolidStyle(segments=seg))
    }
    one_cylinder = 2 * seg + 2
    assert len(meshes["link1"].vertices) == one_cylinder
    assert len(meshes["link2"].vertices) == one_cylinder
    assert len(meshes["link4"].vertices) == one_cylinder
    assert len(meshes["link3"].vertices) > 2 * one_cylinder  # two rods and an elbow


def test_frame_arrows_along_axes():
    mech = load("rrrrs-perpendicular")
    frames = chain_frames(rows_of(mech), GENERAL)
    meshes = {m.name: m for m in solid_model(mech, GENERAL, frames=True)}
    for i, pose in enumerate(frames):
        for k, label in enumerate("xyz"):
            arrow = meshes[f"frame{i}.{label}"].vertices
            axis = principal_axis(arrow)
            assert abs(abs(axis @ pose[:3, k]) - 1.0) < 1e-9
            tip = arrow[np.argmax((arrow - pose[:3, 3]) @ pose[:3, k])]
            assert (tip - pose[:3, 3]) @ pose[:3, k] > 0


def test_proportions_follow_the_length_scale():
    small = solid_model(load("rrrrs-perpendicular"), GENERAL)
    large = solid_model(load("rrrrs-perpendicular", r=2.5), GENERAL)
    assert [m.name for m in small] == [m.name for m in large]
    for a, b in zip(small, large, strict=True):
        np.testing.assert_array_equal(a.faces, b.faces)
        np.testing.assert_allclose(b.vertices, 2.5 * a.vertices, atol=1e-12)


def test_solid_scale_is_the_median_length():
    # Perpendicular: |a| = |d| = r/sqrt(2) four times, |a_4| = |S| = r.
    assert solid_scale(load("rrrrs-perpendicular", r=3)) == pytest.approx(3 / np.sqrt(2))


def test_rejects_a_batch_of_configurations():
    with pytest.raises(ValueError, match=r"expected one configuration of shape \(4,\)"):
        solid_model(load("rrrrs-perpendicular"), np.zeros((2, 4)))


# ----- other loops: rigid closures, prismatic joints, the base plate below the motion --------
def test_rigid_closure_has_no_ball_and_the_last_link_is_the_base():
    from linkages import parallelogram, parallelogram_theta

    mech, _ = parallelogram()
    theta = parallelogram_theta(0.8)
    meshes = {m.name: m for m in solid_model(mech, theta)}
    assert "spherical" not in meshes
    assert meshes["link4"].color == SolidStyle().ground_color
    for mesh in meshes.values():
        assert_closed(mesh)
    # link 4 runs from O_3 to O_4 = O_0, which stays at the base origin
    rows = [(0.0, a, 0.0) for a in (2.0, 1.0, 2.0, 1.0)]
    frames = chain_frames(rows, theta)
    np.testing.assert_allclose(frames[-1], np.eye(4), atol=1e-12)
    link4 = meshes["link4"].vertices
    assert distance_to_segment(link4, frames[3][:3, 3], frames[4][:3, 3]).max() < 0.2


def test_prismatic_joint_is_a_sleeve_with_a_rail_through_it():
    from linkages import SLIDER_CONFIGURATION, slider_loop

    mech, _ = slider_loop()
    extent = SolidExtent(travel={3: (0.5, 1.5)})
    meshes = {m.name: m for m in solid_model(mech, SLIDER_CONFIGURATION, extent=extent)}
    for mesh in meshes.values():
        assert_closed(mesh)
    poses = body_poses(mech, SLIDER_CONFIGURATION)  # frames 0..4 (checked in test_export)
    o2, z2 = poses[2][:3, 3], poses[2][:3, 2]
    sleeve = meshes["joint3"].vertices
    assert len(sleeve) == 8  # a box
    np.testing.assert_allclose(sleeve.mean(axis=0), o2, atol=1e-12)  # centred at O_2
    (rail, *_rest) = next(
        p for p in placed_parts(mech, SLIDER_CONFIGURATION, extent=extent) if p.name == "link3"
    ).primitives
    for end in (rail.p0, rail.p1):  # both ends on the axis Z_2 through O_2
        assert np.linalg.norm(np.cross(end - o2, z2)) < 1e-12
    d3 = SLIDER_CONFIGURATION[2]
    along = sorted([(rail.p0 - o2) @ z2, (rail.p1 - o2) @ z2])
    # from the elbow H_2 = O_2 + d3 Z_2 back beyond the sleeve at the longest travel (1.5)
    assert along[1] == pytest.approx(d3, abs=1e-12)
    assert along[0] < d3 - 1.5 - SolidStyle().joint_half_length * solid_scale(mech)


def test_base_plate_is_below_every_configuration_shown():
    mech = load("rrrrs-perpendicular")
    low = np.array([0.0, np.pi / 2, 0.0, 0.0])  # theta2 = 90 deg swings link 2 downwards
    lowest = chain_frames(rows_of(mech), low)
    floor = min(f[2, 3] for f in lowest)
    extent = SolidExtent.of(mech, np.array([GENERAL, low]))
    assert extent.floor <= floor + 1e-12
    ground = next(p for p in placed_parts(mech, low, extent=extent) if p.name == "ground")
    (plate,) = [p for p in ground.primitives if isinstance(p, Box)]
    top = plate.center[2] + plate.half_extents[2]
    links = np.vstack(
        [m.vertices for m in solid_model(mech, low, extent=extent) if m.kind == "link"]
    )
    assert top < links[:, 2].min()
    # without the extent the plate sits higher, where this configuration passes through it
    ground = next(p for p in placed_parts(mech, low) if p.name == "ground")
    (plate,) = [p for p in ground.primitives if isinstance(p, Box)]
    assert plate.center[2] + plate.half_extents[2] > links[:, 2].min()


def test_spherical_linkage_is_drawn_on_a_sphere_about_its_centre():
    """All axes of a spherical 4R meet at the origin: each joint is drawn on its own axis
    at distance R from it (axes by hand-computed D-H frames), and every link is a chain
    of rods on the sphere of radius R, not a ball at the origin."""
    from loopmodes.model.mechfile import parse_mechanism

    mech = parse_mechanism(SPHERICAL_4R_DEG, source="s.toml")
    theta = np.radians([-81.6455, -151.1033, 78.7035, 142.1787])
    frames = chain_frames(rows_of(mech), theta)
    parts = {p.name: p for p in placed_parts(mech, theta)}
    radius = solid_scale(mech)
    for i in range(1, 5):
        (axis,) = parts[f"joint{i}"].primitives
        centre = 0.5 * (axis.p0 + axis.p1)
        z = frames[i - 1][:3, 2]
        assert np.allclose(centre, radius * z, atol=1e-12)
        assert np.allclose(np.cross(axis.p1 - axis.p0, z), 0, atol=1e-12)
    for i in range(1, 5):
        rods = [p for p in parts[f"link{i}"].primitives if hasattr(p, "p0")]
        assert len(rods) >= 2
        ends = np.array([e for r in rods for e in (r.p0, r.p1)])
        assert np.allclose(np.linalg.norm(ends, axis=1), radius, atol=1e-12)
        # the arc runs from joint i's axis to joint i+1's (joint 5 = joint 1: link 4 is the
        # base, placed at frame 0; theta, rounded to 1e-4 deg, closes the loop to ~1e-7)
        z_from, z_to = frames[i - 1][:3, 2], frames[i % 4][:3, 2]
        tol = 1e-12 if i < 4 else 1e-6
        assert min(np.linalg.norm(ends - radius * z_from, axis=1)) < tol
        assert min(np.linalg.norm(ends - radius * z_to, axis=1)) < tol


def test_sarrus_plates_carry_both_hinges_and_stay_parallel():
    """The Sarrus's top plate (link 3) and base (link 6) are drawn as plates in the plane of
    the two hinges each carries; along the straight-line motion the top plate translates
    without turning (Sarrus 1853), so the two plates stay parallel."""
    from loopmodes.analysis.general import find_modes_general
    from loopmodes.views.solid import Box, body_poses, solid_parts

    mech = load("sarrus")
    plates = {
        p.name: (p.body, prim)
        for p in solid_parts(mech)
        for prim in p.primitives
        if isinstance(prim, Box) and p.kind == "link"
    }
    assert set(plates) == {"link3", "link6"}
    straight = [m for m in find_modes_general(mech).modes if m.dof == 1]
    assert straight
    for mode in straight:
        for sample in mode.samples:
            theta = np.array(sample.theta)
            poses = body_poses(mech, theta)
            frames = chain_frames(rows_of(mech), theta)
            normals = {}
            for name, (body, box) in plates.items():
                normal = poses[body][:3, :3] @ box.rotation[:, 2]
                i = int(name[-1])
                for hinge in (i, i % mech.n_joints + 1):  # joint i on frame i-1, i+1 on i
                    axis = frames[hinge - 1][:3, 2]
                    assert abs(normal @ axis) < 1e-9
                normals[name] = normal
            assert abs(abs(normals["link3"] @ normals["link6"]) - 1) < 1e-9
