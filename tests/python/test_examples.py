"""examples/python: each runs as a user would run it, with Debian's python3, and prints what it promises."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

import recal
from conftest import REPOSITORY, rigid, shared_data, transformed

EXAMPLES = REPOSITORY / "examples" / "python"


def run_example(name, *arguments):
    environment = dict(os.environ, PYTHONPATH=str(Path(recal.__file__).resolve().parents[1]))
    return subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, arguments)], capture_output=True,
                          text=True, env=environment, timeout=120)


def test_examples_are_short():
    for example in EXAMPLES.glob("*.py"):
        assert len(example.read_text().splitlines()) < 40, example


def test_register_example_on_two_point_cloud_files(tmp_path):
    target = recal.read_point_cloud(str(shared_data("pcl_bunny/bun0.pcd")))
    T = rigid([0, 1, 0], 6, [0.01, 0, 0.005])
    recal.write_point_cloud(str(tmp_path / "source.ply"), transformed(target.points, np.linalg.inv(T)))
    result = run_example("register.py", tmp_path / "source.ply", shared_data("pcl_bunny/bun0.pcd"))
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("converged after")
    assert "T_target_source" in result.stdout and "inlier RMSE" in result.stdout


def test_recalibrate_example_writes_the_calibration(bumped_cell, tmp_path):
    _, directory = bumped_cell
    reference = tmp_path / "reference"
    shutil.copytree(directory / "reference", reference)
    result = run_example("recalibrate.py", reference, directory / "current", "--out", reference / "calibration.json")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ACCEPTED: ") and "written to" in result.stdout
    written = recal.Calibration.load(str(reference / "calibration.json"))
    assert written.recalibration["current_recording"] == str(directory / "current")
    assert len(list((reference / "calibration_history").iterdir())) == 1


def test_recalibrate_example_prints_the_next_step_of_a_rejection(bumped_cell, tmp_path):
    scenario, directory = bumped_cell
    empty = tmp_path / "covered"
    writer = recal.RecordingWriter(str(empty), scenario.current.calibration)
    writer.write_frame(recal.Frame(np.zeros((424, 512), np.uint16)))
    result = run_example("recalibrate.py", directory / "reference", empty)
    assert result.returncode == 1
    assert result.stdout.startswith("REJECTED (too_few_points)") and "next step:" in result.stdout


def python_snippets(document):
    """The ```python blocks of a document's "## Python" section."""
    text = (REPOSITORY / document).read_text()
    section = text[text.index("## Python\n"):]
    section = section[:section.find("\n## ", 1)]
    return [block.split("```", 1)[0] for block in section.split("```python\n")[1:]]


def test_the_python_snippets_of_the_readme_and_the_user_guide_run(tmp_path):
    for document in ("README.md", "docs/USER_GUIDE.md"):
        snippets = python_snippets(document)
        assert snippets, document
        for k, snippet in enumerate(snippets):
            script = tmp_path / f"snippet_{k}.py"
            script.write_text(snippet)
            environment = dict(os.environ, PYTHONPATH=str(Path(recal.__file__).resolve().parents[1]))
            result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=environment,
                                    cwd=tmp_path, timeout=120)
            assert result.returncode == 0, f"{document} snippet {k}: {result.stderr}"
            assert "accepted" in result.stdout.lower() or "converged" in result.stdout, result.stdout
