"""The command line as a user meets it: outputs, JSON contract, error paths."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from loopmodes.cli import main
from loopmodes.kinematics.collapse import collapsed_closure
from loopmodes.model.mechfile import load, parse_mechanism, preset_text

from independent import end_points


def run(*args, capsys=None):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_presets_lists_both(capsys):
    code, out, _ = run("presets", capsys=capsys)
    assert code == 0
    assert "rrrrs-perpendicular" in out and "rrrrs-parallel" in out
    assert "reconstructed" in out


def test_solve_json_contract(capsys):
    code, out, _ = run(
        "solve", "rrrrs-perpendicular", "--theta1", "60", "45", "--json", capsys=capsys
    )
    assert code == 0
    doc = json.loads(out)
    assert doc["mechanism"] == "rrrrs-perpendicular"
    assert doc["tolerance"] == 1e-9
    first, second = doc["results"]
    assert first["theta1"] == pytest.approx(np.radians(60))
    assert len(first["coefficients"]) == 5
    assert first["theta2_free"] is False
    assert len(first["solutions"]) == 3
    assert second["theta2_free"] is True  # samples of the free fibre, as the text lists
    assert len(second["solutions"]) > 0 and all(i["fibre_sample"] for i in second["solutions"])
    rows = [
        (-np.pi / 2, 1 / np.sqrt(2), 0),
        (np.pi / 2, 0, -1 / np.sqrt(2)),
        (np.pi / 2, 1 / np.sqrt(2), 1 / np.sqrt(2)),
        (np.pi / 2, -1, 0),
    ]
    for item in first["solutions"]:
        theta = np.array([item["theta"]])
        assert np.all(theta > -np.pi) and np.all(theta <= np.pi)
        assert np.linalg.norm(end_points(rows, theta) - [1, 0, 0]) < 1e-9
        assert item["residual"] < 1e-9


def test_solve_with_parameter(capsys):
    code, out, _ = run(
        "solve", "rrrrs-perpendicular", "--set", "r=2.5", "--theta1", "60", "--json", capsys=capsys
    )
    assert code == 0
    doc = json.loads(out)
    assert doc["length_scale"] == pytest.approx(2.5)
    assert len(doc["results"][0]["solutions"]) == 3  # scaling does not change angles


def test_analyze_writes_outputs(tmp_path, capsys):
    code, out, err = run(
        "analyze",
        "rrrrs-parallel",
        "--out",
        str(tmp_path),
        "--json",
        "--frames",
        "8",
        capsys=capsys,
    )
    assert code == 0
    doc = json.loads(out)
    assert [p["exact"] for p in doc["vanishing"]["points"]] == ["-pi/4", "pi/4"]
    assert doc["mechanism"]["reconstruction"] is True
    for name in (
        "figures/coefficients.png",
        "figures/coefficients.svg",
        "figures/theta2.png",
        "figures/theta2.svg",
        "figures/modes.png",
        "analysis.json",
        "branches.csv",
        "summary.txt",
        "report.html",
        "report.md",
        "viewer.html",
        "animations/mode-1.gif",
        "animations/transition-10.gif",
        "pictures/mode-7.png",
    ):
        assert (tmp_path / name).stat().st_size > 0, name
    html = (tmp_path / "report.html").read_text()
    assert "pi/4" in html and "Motion modes" in html and "Compared with the paper" in html
    assert "http://" not in html and "https://" not in html
    assert "branches" in err  # progress on stderr
    assert not list(tmp_path.rglob("*.tmp*")) and not list(tmp_path.glob(".loopmodes-staging*"))
    # every file listed, relative to the output folder, whatever the working directory
    listed = [p for paths in doc["figures"].values() for p in paths]
    assert len(listed) == len(set(listed)) > 20
    for p in listed:
        assert not p.startswith("/") and (tmp_path / p).is_file(), p
    assert json.loads((tmp_path / "analysis.json").read_text())["figures"] == doc["figures"]
    assert {p["name"] for p in doc["paths"]["modes"]} == {f"mode-{k}" for k in range(1, 8)}


def test_rerun_replaces_what_loopmodes_wrote_and_nothing_else(tmp_path, capsys):
    mine = tmp_path / "notes.txt"
    mine.write_text("my own file")
    code, _, _ = run(
        "analyze", "rrrrs-parallel", "--out", str(tmp_path), "--frames", "8", capsys=capsys
    )
    assert code == 0
    first = {p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file()}
    assert any(p.name == "transition-10.gif" for p in first)  # parallel: 10 transitions
    code, _, _ = run(
        "analyze", "rrrrs-perpendicular", "--out", str(tmp_path), "--no-animations", capsys=capsys
    )
    assert code == 0
    second = {p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file()}
    assert mine.read_text() == "my own file"
    assert not (tmp_path / "animations").exists()  # written before, not now: removed
    assert not (tmp_path / "pictures" / "mode-7.png").exists()  # the parallel's 7th mode
    listed = json.loads((tmp_path / ".loopmodes-files.json").read_text())
    assert second == {Path(p) for p in listed} | {Path("notes.txt"), Path(".loopmodes-files.json")}
    doc = json.loads((tmp_path / "analysis.json").read_text())
    assert doc["mechanism"]["name"] == "rrrrs-perpendicular" and "animations" not in str(
        doc["figures"].get("animations", [])
    )


@pytest.mark.parametrize("frames", ["3", "x", "100000"])
def test_bad_frames_exit_2(frames, tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "loopmodes",
            "analyze",
            "rrrrs-parallel",
            "--out",
            str(tmp_path / "o"),
            "--frames",
            frames,
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and "--frames" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


LIMITED = """
import resource, sys
from loopmodes.cli import main
resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
sys.exit(main(sys.argv[1:]))
"""


def run_limited(limit: int, *args: str):
    """The command line in a child whose files may not grow beyond ``limit`` bytes."""
    return subprocess.run(
        [sys.executable, "-c", LIMITED.format(limit=limit), *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.parametrize("limit", [40_000, 900_000])
def test_analyze_under_a_file_size_limit_leaves_nothing(tmp_path, limit):
    out = tmp_path / "out"
    proc = run_limited(limit, "analyze", "rrrrs-perpendicular", "--out", str(out), "--frames", "8")
    assert proc.returncode in (1, 2), proc.stderr
    assert "Traceback" not in proc.stderr
    assert "cannot write the results" in proc.stderr and "nothing was written" in proc.stderr
    assert not out.exists()  # the folder it created is gone again


def test_analyze_under_a_limit_keeps_the_previous_results(tmp_path, capsys):
    code, _, _ = run(
        "analyze", "rrrrs-parallel", "--out", str(tmp_path), "--no-animations", capsys=capsys
    )
    assert code == 0
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    proc = run_limited(
        200_000, "analyze", "rrrrs-perpendicular", "--out", str(tmp_path), "--frames", "8"
    )
    assert proc.returncode in (1, 2) and "Traceback" not in proc.stderr
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before  # no half report, no temporary file, the old one intact


def test_export_under_a_file_size_limit_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "perp.glb"
    proc = run_limited(4_000, "export", "rrrrs-perpendicular", str(target), "--theta1", "60")
    assert proc.returncode in (1, 2) and "Traceback" not in proc.stderr
    assert "cannot write" in proc.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "no-such-thing", "--theta1", "0"], "not a preset name"),
        (["solve", "rrrrs-perpendicular", "--set", "q=1", "--theta1", "0"], "unknown parameter"),
        (["solve", "rrrrs-perpendicular", "--set", "r", "--theta1", "0"], "expected NAME=VALUE"),
        (["solve", "rrrrs-perpendicular", "--set", "r=1/0", "--theta1", "0"], "division by zero"),
        (["solve", "rrrrs-perpendicular", "--set", "r=nan", "--theta1", "0"], "undefined name"),
    ],
)
def test_input_errors_exit_2_without_traceback(args, message, capsys):
    code, out, err = run(*args, capsys=capsys)
    assert code == 2
    assert message in err
    assert "Traceback" not in err and out == ""


def test_bad_file_names_file_and_field(tmp_path, capsys):
    path = tmp_path / "typo.toml"
    path.write_text(
        preset_text("rrrrs-perpendicular").replace('a = "r/sqrt(2)"', 'a = "rr/sqrt(2)"', 1)
    )
    out_dir = tmp_path / "out"
    code, _out, err = run("analyze", str(path), "--out", str(out_dir), capsys=capsys)
    assert code == 2
    assert str(path) in err and "joints[1].a" in err and "did you mean 'r'" in err
    assert not out_dir.exists()


def test_unreachable_centre(tmp_path, capsys):
    path = tmp_path / "far.toml"
    path.write_text(
        preset_text("rrrrs-perpendicular").replace('center = ["r", 0, 0]', "center = [50, 0, 0]")
    )
    out_dir = tmp_path / "out"
    code, _, err = run("analyze", str(path), "--out", str(out_dir), capsys=capsys)
    assert code == 2 and "closes for no theta_1" in err and "closure.center" in err
    assert not out_dir.exists()
    code, _, err = run("solve", str(path), "--theta1", "10", capsys=capsys)
    assert code == 2 and "closes for no theta_1" in err


def test_bad_theta_and_usage_exit_2():
    for args in (
        ["solve", "rrrrs-perpendicular", "--theta1", "nan"],
        ["solve", "rrrrs-perpendicular", "--theta1", "x"],
        ["solve", "rrrrs-perpendicular"],
        ["frobnicate"],
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "loopmodes", *args], capture_output=True, text=True, timeout=60
        )
        assert proc.returncode == 2, args
        assert "Traceback" not in proc.stderr


def test_help_explains():
    proc = subprocess.run(
        [sys.executable, "-m", "loopmodes", "solve", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0
    assert "degrees" in proc.stdout and "--json" in proc.stdout


def test_export_mjcf_loads_and_closes(tmp_path, capsys):
    import mujoco

    path = tmp_path / "perp.xml"
    code, out, _ = run("export", "rrrrs-perpendicular", str(path), "--theta1", "60", capsys=capsys)
    assert code == 0 and "3 keyframe(s)" in out
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nkey == 3 and model.neq == 1
    rows = [
        (-np.pi / 2, 1 / np.sqrt(2), 0),
        (np.pi / 2, 0, -1 / np.sqrt(2)),
        (np.pi / 2, 1 / np.sqrt(2), 1 / np.sqrt(2)),
        (np.pi / 2, -1, 0),
    ]
    for k in range(model.nkey):
        qpos = model.key_qpos[k]
        assert np.degrees(qpos[0]) == pytest.approx(60)
        assert np.linalg.norm(end_points(rows, qpos[None, :]) - [1, 0, 0]) < 1e-6


def test_export_rejects_open_configuration_and_unknown_format(tmp_path, capsys):
    code, _, err = run(
        "export",
        "rrrrs-perpendicular",
        str(tmp_path / "a.glb"),
        "--theta",
        "0",
        "0",
        "0",
        "0",
        capsys=capsys,
    )
    assert code == 2 and "does not close the loop" in err
    code, _, err = run("export", "rrrrs-perpendicular", str(tmp_path / "a.obj"), capsys=capsys)
    assert code == 2 and "unknown output format" in err
    assert not list(tmp_path.iterdir())


def test_analyze_json_says_at_the_top_whether_the_answer_is_certified(capsys, singular):
    """The parallelogram (two modes meeting in the two flat configurations, by hand): the
    document says at its top level that the answer is certified, and each mode and
    transition how."""
    code = main(["analyze", "planar-parallelogram", "--json", "--timeout", "60"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["certified"] is True and doc["unproved"] == []
    assert [m["dof"] for m in doc["modes"]] == [1, 1] and len(doc["transitions"]) == 2
    assert all(m["certificate"].startswith("elimination route") for m in doc["modes"])
    assert all(t["certified"] and "msolve" in t["certificate"] for t in doc["transitions"])
    assert doc["isolated_configurations"] == []


# ----- issue 13: outputs checked first, small things ----------------------------------
PERPENDICULAR_ROWS = [
    (-np.pi / 2, 1 / np.sqrt(2), 0),
    (np.pi / 2, 0, -1 / np.sqrt(2)),
    (np.pi / 2, 1 / np.sqrt(2), 1 / np.sqrt(2)),
    (np.pi / 2, -1, 0),
]


def test_solve_json_holds_the_free_fibre_samples_the_text_shows(capsys):
    """At theta1 = 45 deg every QME coefficient of the perpendicular RRRRS vanishes (the
    paper, Section 4.1): the text lists samples of the free theta2; the JSON the same."""
    code, out, _ = run("solve", "rrrrs-perpendicular", "--theta1", "45", capsys=capsys)
    assert code == 0
    shown = [line for line in out.splitlines() if "sample theta = [" in line]
    code, out, _ = run("solve", "rrrrs-perpendicular", "--theta1", "45", "--json", capsys=capsys)
    assert code == 0
    (result,) = json.loads(out)["results"]
    assert result["theta2_free"] is True
    samples = result["solutions"]
    assert len(samples) == len(shown) >= 4
    for item, line in zip(samples, shown, strict=True):
        assert item["fibre_sample"] is True
        text = line.split("[", 1)[1].split("]", 1)[0]
        assert np.degrees(item["theta"]) == pytest.approx([float(v) for v in text.split(",")],
                                                          abs=1e-4)  # fmt: skip
        theta = np.array([item["theta"]])
        assert theta[0, 0] == pytest.approx(np.pi / 4)
        assert np.linalg.norm(end_points(PERPENDICULAR_ROWS, theta) - [1, 0, 0]) < 1e-9
    assert len({round(i["theta"][1], 6) for i in samples}) == len(samples)  # theta2 varies


def test_repeated_input_is_refused(capsys):
    code, out, err = run("solve", "planar-parallelogram", "--input", "theta1=30", "--input",
                         "theta1=40", capsys=capsys)  # fmt: skip
    assert code == 2 and out == ""
    assert "--input" in err and "theta1" in err and "more than once" in err
    assert "Traceback" not in err


def test_collapsed_mechanism_is_said_to_be_degenerate(capsys):
    """r = 0 makes every length of the perpendicular RRRRS zero: O_4 is the origin in every
    configuration, S too, so every configuration 'closes'."""
    code, _, err = run("solve", "rrrrs-perpendicular", "--set", "r=0", "--input", "theta1=30",
                         capsys=capsys)  # fmt: skip
    assert code == 0
    assert "degenerate mechanism" in err and "collapsed to a point" in err
    code, _, err = run("solve", "rrrrs-perpendicular", "--set", "r=2", "--theta1", "30",
                       capsys=capsys)  # fmt: skip
    assert code == 0 and "degenerate" not in err
    # zero lengths are no collapse under a rigid closure (a spherical 4R: every a, d = 0),
    # nor where one zero length leaves the chain's end moving (a_2 = 0 of the preset)
    spherical = parse_mechanism(
        "name = 's4r'\n" + "".join(f"[[joints]]\nalpha = {t}\na = 0\nd = 0\n"
                                    for t in (0.5, 0.7, 0.6, 0.9)) + "[closure]\ntype = 'rigid'\n"
    )  # fmt: skip
    assert collapsed_closure(spherical) is None
    assert collapsed_closure(load("rrrrs-perpendicular")) is None
    assert collapsed_closure(load("rrrrs-perpendicular", r=0)) is not None


def _no_analysis_ran(err: str) -> bool:
    return "components" not in err and "coefficients" not in err and "branches" not in err


def test_analyze_out_onto_a_file_fails_before_the_analysis(tmp_path, capsys):
    blocker = tmp_path / "results.txt"
    blocker.write_text("mine")
    for out in (blocker, blocker / "sub"):
        code, stdout, err = run("analyze", "planar-parallelogram", "--out", str(out),
                                capsys=capsys)  # fmt: skip
        assert code == 2 and stdout == ""
        assert str(out) in err and "is a file" in err and _no_analysis_ran(err), err
    assert blocker.read_text() == "mine" and sorted(tmp_path.iterdir()) == [blocker]


def test_paper_out_onto_a_file_fails_at_once(tmp_path, capsys):
    blocker = tmp_path / "out"
    blocker.write_text("mine")
    code, stdout, err = run("paper", "--out", str(blocker), capsys=capsys)
    assert code == 2 and stdout == "" and "is a file" in err and _no_analysis_ran(err)


def test_export_under_a_file_names_the_path(tmp_path, capsys):
    blocker = tmp_path / "dir"
    blocker.write_text("mine")
    target = blocker / "p.glb"
    code, stdout, err = run("export", "planar-parallelogram", str(target), capsys=capsys)
    assert code == 2 and stdout == ""
    assert str(target) in err and "is a file, not a folder" in err
    assert "File exists" not in err and "Traceback" not in err
    assert sorted(tmp_path.iterdir()) == [blocker]


def test_unwritable_folder_is_refused_first(capsys):
    """/sys cannot be written, not even by the superuser (permission bits would not tell)."""
    try:
        Path("/sys/.loopmodes-write-test").touch()
    except OSError:
        pass
    else:  # pragma: no cover
        Path("/sys/.loopmodes-write-test").unlink()
        pytest.skip("/sys is writable here")
    for args in (("analyze", "planar-parallelogram", "--out", "/sys/loopmodes-out"),
                 ("export", "planar-parallelogram", "/sys/p.xml")):  # fmt: skip
        code, stdout, err = run(*args, capsys=capsys)
        assert code == 2 and stdout == "" and "/sys" in err and "cannot be written" in err
        assert _no_analysis_ran(err)
