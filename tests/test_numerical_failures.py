"""Numerical failures inside a route: the next route answers and the output says so.

The inputs are those the command-line fuzzing (benchmarks/fuzz_cli.py) found tracebacks
on: a Sarrus linkage with alpha_2 = 1e-100 (a singular damped system in the local test),
a spherical-closure 4R with a_1 = 1e-9 (exact coefficients beyond the range of floats:
NaN equations while tracing), a rigid 4R that closes nowhere (Singular's unit ideal, a
'component' of dimension -1). Every configuration reported is checked by the D-H chain
written out in `independent`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

from loopmodes.analysis.engines import default_engines
from loopmodes.analysis.general import find_modes_general
from loopmodes.cli import main
from loopmodes.limits import Deadline
from loopmodes.model.mechfile import load, preset_text

from independent import chain_frames

SPHERICAL_4R = """
name = "random-spherical-4"
angle_unit = "rad"
joints = [
    { alpha = 0.114895, a = 1e-09, d = -0.344078 },
    { alpha = -0.998706, a = 0.671307, d = 0.306629 },
    { alpha = 2.88398, a = 1.40701, d = -0.736596 },
    { alpha = -0.29286, a = 0, d = 0.416187 },
]
[closure]
type = "spherical"
center = [-0.5791207311960772, 1.5248821682398535, 0.2704412382405829]
"""


def _analyze_json(path, capsys, *extra):
    code = main(["analyze", str(path), "--json", "--timeout", "120", *extra])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, (json.loads(out) if code == 0 else None), err


def _configurations(doc) -> list[list[float]]:
    found = []
    for mode in doc["modes"]:
        found += mode["samples"]
        for branch in mode.get("branches", []):
            found += branch.get("points", [])
    found += [t["theta"] for t in doc["transitions"]]
    found += [c["theta"] for c in doc["isolated_configurations"]]
    return found


def _rows(doc):
    return [(j["alpha_value"], j["a_value"], j["d_value"]) for j in doc["mechanism"]["joints"]]


def test_sarrus_with_a_twist_of_1e100_answers(tmp_path, capsys):
    text = preset_text("sarrus").replace(
        "alpha = 0\na = 1\nd = 0\n", "alpha = 1e-100\na = 1\nd = 0\n", 1
    )
    assert "1e-100" in text
    path = tmp_path / "sarrus.toml"
    path.write_text(text)
    code, doc, err = _analyze_json(path, capsys)
    assert code == 0, err
    rows = _rows(doc)
    configurations = _configurations(doc)
    assert configurations
    for theta in configurations:
        pose = chain_frames(rows, theta)[-1]
        assert np.linalg.norm(pose[:3, 3]) + np.linalg.norm(pose[:3, :3] - np.eye(3)) < 1e-8


def test_spherical_4r_with_a_link_of_1e9_answers(tmp_path, capsys):
    path = tmp_path / "s4.toml"
    path.write_text(SPHERICAL_4R)
    code, doc, err = _analyze_json(path, capsys)
    assert code == 0, err
    assert doc["modes"], "the loop closes at the configuration it was built from"
    center = np.array(doc["mechanism"]["closure"]["center_value"])
    for theta in _configurations(doc):
        assert np.linalg.norm(chain_frames(_rows(doc), theta)[-1][:3, 3] - center) < 1e-8


def test_unit_ideal_means_the_loop_closes_nowhere(tmp_path, capsys):
    """A spatial 4R under a rigid closure: 6 conditions on 4 joints, generic values: no
    configuration, not even a complex one (msolve says so too)."""
    text = (
        preset_text("rrrrs-generic-rational").split("[closure]")[0] + '[closure]\ntype = "rigid"\n'
    )
    path = tmp_path / "rigid4r.toml"
    path.write_text(text)
    code, _, err = _analyze_json(path, capsys, "--engine", "singular")
    assert code == 2
    assert "cannot close anywhere" in err and "unit ideal" in err


@dataclass(frozen=True)
class SingularSystem:
    """An engine of the registry whose linear algebra breaks down (a singular system), as
    a route on extreme values does."""

    name: str = "elimination"

    def supports(self, mechanism, ideal):
        return None

    def run(self, mechanism, ideal, deadline):
        return np.linalg.solve(np.zeros((2, 2)), np.ones(2))


def test_a_route_failing_numerically_hands_over_to_the_next():
    """The parallelogram has two modes (the literature); with the first engine failing
    numerically, the next one finds them and the notes say what happened."""
    engines = {**default_engines(), "elimination": SingularSystem()}
    found = find_modes_general(load("planar-parallelogram"), engines=engines,
                               deadline=Deadline.after(120))  # fmt: skip
    assert found.engine != "elimination"
    assert len(found.modes) == 2 and all(m.dof == 1 for m in found.modes)
    notes = " ".join(found.engine_notes)
    assert "engine elimination failed numerically (LinAlgError" in notes
    assert "the next route answers" in notes


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__])


PRISMATIC_6 = """
name = "p3-0"
joints = [
    { alpha = 1.45744, a = 0.980326, type = "prismatic", theta = 1.88508 },
    { alpha = -2.63797, a = 1.0207, d = -0.904225 },
    { alpha = 2.80907, a = 0.803631, type = "prismatic", theta = -1.19754 },
    { alpha = -1.86064, a = 0.521229, d = -0.62281 },
    { alpha = 0.793702, a = 1.93397, d = -0.578332 },
    { alpha = 0.348086, a = 1.82207, type = "prismatic", theta = 1.99817 },
]
[closure]
type = "spherical"
center = [-0.8651959014439023, 0.3983609895355611, -0.8725479069247227]
"""


def test_numerical_route_holds_prismatic_joints(tmp_path):
    """Six joints, three prismatic, closed by a spherical joint at a point the chain
    reaches: 3 DOF (6 joints, 3 conditions). The numerical route's fibres hold joint 1, a
    prismatic one (it had looked up an angle's cosine and sine for it: KeyError)."""
    path = tmp_path / "p3.toml"
    path.write_text(PRISMATIC_6)
    mech = load(path)
    found = find_modes_general(mech, engines={}, deadline=Deadline.after(120))
    assert found.engine == "numerical" and found.modes
    assert all(m.dof == 3 for m in found.modes)
    center = np.array([-0.8651959014439023, 0.3983609895355611, -0.8725479069247227])
    rows = [(1.45744, 0.980326), (-2.63797, 1.0207), (2.80907, 0.803631), (-1.86064, 0.521229),
            (0.793702, 1.93397), (0.348086, 1.82207)]  # fmt: skip
    fixed = {0: 1.88508, 2: -1.19754, 5: 1.99817}  # theta of the prismatic joints
    offsets = {1: -0.904225, 3: -0.62281, 4: -0.578332}
    for mode in found.modes:
        for sample in mode.samples:
            q = sample.theta
            table = [(alpha, a, q[k] if k in fixed else offsets[k]) for k, (alpha, a)
                     in enumerate(rows)]  # fmt: skip
            angles = [fixed.get(k, q[k]) for k in range(6)]
            assert np.linalg.norm(chain_frames(table, angles)[-1][:3, 3] - center) < 1e-8


def test_a_dimension_msolve_does_not_confirm_is_an_msolve_failure():
    """The general 6R is rigid (16 complex assemblies, the literature): asked for real
    points of it as a curve, the search says that msolve disagrees instead of failing
    with an internal error (a modular prime lifted under a short budget had done so)."""
    from loopmodes.algebra.msolve import MsolveFailed
    from loopmodes.algebra.realpoints import sample_real_points
    from loopmodes.analysis.general import exact_loop_ideal

    mech = load("general-6r")
    ideal, _ = exact_loop_ideal(mech)
    with pytest.raises(MsolveFailed, match="of dimension 0 .*not of dimension 1"):
        sample_real_points(ideal.generators, ideal.ring, 1, mech, deadline=Deadline.after(60))


def test_correction_stops_where_the_equations_overflow():
    """d^200 - 1 at d = 1e10 is beyond the range of floats: the Gauss-Newton correction of
    curve tracing reports no convergence instead of a least-squares failure on NaN."""
    from loopmodes.algebra.evaluate import JointEquations, NumericPolynomial
    from loopmodes.kinematics.tracing import correct

    polynomial = NumericPolynomial(
        exponents=np.array([[200], [0]]), coefficients=np.array([1.0, -1.0])
    )
    equations = JointEquations.of([polynomial], ("prismatic",))
    with np.errstate(over="ignore", invalid="ignore"):
        assert not np.isfinite(equations(np.array([[1e10]]))[0]).all()
        point, residual, converged = correct(equations, np.array([1e10]), np.zeros(1))
    assert not converged and residual == np.inf
    point, residual, converged = correct(equations, np.array([1.001]), np.zeros(1))
    assert converged and point[0] == pytest.approx(1.0)  # d^200 = 1 at d = 1


SPHERICAL_7 = """
name = "random-spherical-7"
joints = [
    { alpha = 1e-09, a = 1.68269, d = -0.213825 },
    { alpha = -2.26146, a = 0.373206, d = -0.806761 },
    { alpha = 1.10687, a = 0.729196, type = "prismatic", theta = -1.25918 },
    { alpha = -2.88376, a = 1.55977, type = "prismatic", theta = 1.61391 },
    { alpha = 2.97252, a = 1.96125, type = "prismatic", theta = -2.34009 },
    { alpha = 2.98366, a = 1.56832, type = "prismatic", theta = 2.3422 },
    { alpha = -2.53088, a = 1.92923, d = 0.234722 },
]
[closure]
type = "spherical"
center = [1.8482606808339486, 0.5167961196419887, 1.26370423936824]
"""


def test_mode_samples_close_the_loop_within_the_stated_tolerance(tmp_path, capsys):
    """A 7-joint loop with four prismatic joints (4 DOF): a mode sample had been taken
    from a traced fibre whose loop residual was 2e-7, above the 1e-9 x length scale every
    reported configuration keeps (the component's equations held to rounding there)."""
    path = tmp_path / "s7.toml"
    path.write_text(SPHERICAL_7)
    code = main(["analyze", str(path), "--json", "--timeout", "6"])
    out, err = capsys.readouterr()
    assert code == 0 and "Traceback" not in err
    doc = json.loads(out)
    limit = doc["tolerance"] * doc["length_scale"]
    joints = doc["mechanism"]["joints"]
    center = np.array(doc["mechanism"]["closure"]["center_value"])
    samples = [q for mode in doc["modes"] for q in mode["samples"]]
    assert samples
    for q in samples:
        table = [(j["alpha_value"], j["a_value"], j["d_value"] if j["type"] == "revolute" else v)
                 for j, v in zip(joints, q, strict=True)]  # fmt: skip
        angles = [
            v if j["type"] == "revolute" else j["theta_value"]
            for j, v in zip(joints, q, strict=True)
        ]
        assert np.linalg.norm(chain_frames(table, angles)[-1][:3, 3] - center) <= limit
