"""The command line as a user meets it: help, messages in flag words, pipes, early checks."""

import os
import subprocess
import sys

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import cli, datasets

from helpers import run_cli

_run = run_cli


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    demo = datasets.demo_pair(subdivisions=3)
    demo.source.to_trimesh().export(folder / "m.off")
    demo.target.to_trimesh().export(folder / "n.off")
    mw.save_map(folder / "t0.txt", demo.map)
    mw.save_map(folder / "t1.txt", demo.map, base=1)
    np.savetxt(folder / "pairs.txt", np.column_stack([demo.map, np.arange(demo.source.n_vertices)]), fmt="%d")
    return folder


def test_help_shows_defaults_and_an_example():
    text = cli.build_parser()._subparsers._group_actions[0].choices["analyze"].format_help()
    assert "(default: 0)" in text and "--base {0,1}" in text  # the map's base
    assert "(default: 30)" in text  # k
    assert "example: mapwidget analyze" in text
    assert "examples:" in cli.build_parser().format_help()


def test_messages_name_the_flags(files):
    done = _run("analyze", "m.off", "n.off", "t1.txt", "--quiet", "--no-cache", cwd=files)
    assert done.returncode == 2
    assert "load it with --base 1" in done.stderr and "base=1" not in done.stderr
    done = _run("analyze", "m.off", "n.off", "t0.txt", "--base", "1", "--quiet", "--no-cache", cwd=files)
    assert done.returncode == 2 and "use --base 0" in done.stderr


def test_two_column_file_is_named_as_such(files):
    done = _run("analyze", "m.off", "n.off", "pairs.txt", "--quiet", "--no-cache", cwd=files)
    assert done.returncode == 0
    assert (
        "mapwidget: warning: pairs.txt: the map file has 2 columns; the first was used (pass --column 1 to read another)"
        in done.stderr
    )


def test_figure_path_is_checked_before_the_analysis(files):
    done = _run("analyze", "m.off", "n.off", "t0.txt", "-o", "figure.xyz", "--quiet", "--no-cache", cwd=files)
    assert done.returncode == 2
    assert "cannot write a .xyz figure; use one of" in done.stderr and ".png" in done.stderr
    assert "singular values" not in done.stdout  # nothing was analysed
    done = _run("demo", "-o", files / "missing" / "demo.png", "--quiet", "--no-cache")
    assert done.returncode == 2 and "does not exist" in done.stderr and done.stdout == ""


def test_a_closed_pipe_ends_quietly_and_the_work_completes(files):
    # the reader is gone before the first line is written, as with `| head` on a long output
    read, write = os.pipe()
    os.close(read)
    try:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "mapwidget",
                "analyze",
                "m.off",
                "n.off",
                "t0.txt",
                "--k",
                "10",
                "--quiet",
                "--save",
                "a.npz",
            ],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            cwd=files,
        )
    finally:
        os.close(write)
    assert done.returncode == 0, done.stderr
    assert "Broken pipe" not in done.stderr and "BrokenPipeError" not in done.stderr
    assert mw.load_analysis(files / "a.npz").k == 10


def test_demo_table_is_aligned():
    done = _run("demo", "--quiet", "--no-cache")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("planted defects"))
    table = lines[start + 1 : start + 5]
    assert table[0].split() == ["planted", "region", "indicator", "AUC"]
    # the AUC column starts at one position in every row
    assert len({line.rindex(" ") for line in table}) == 1
    assert all(float(line.split()[-1]) > 0.9 for line in table[1:])


# -- mapwidget diagnose ------------------------------------------------------------------
@pytest.fixture(scope="module")
def diag_files(tmp_path_factory):
    """The demo pair with a tricky name, its map, a reverse map and .vts ground truth."""
    folder = tmp_path_factory.mktemp("diagnose")
    demo = datasets.demo_pair(subdivisions=3)
    name = "<img src=x onerror=alert(1)>"
    demo.source.to_trimesh().export(folder / "m.off")
    demo.target.to_trimesh().export(folder / "n.off")
    mw.save_map(folder / "t.txt", demo.map)
    mw.save_map(folder / "rev.txt", np.arange(demo.target.n_vertices))
    mw.save_map(folder / "short.txt", np.arange(10))
    rows = np.arange(1, demo.source.n_vertices + 1)
    np.savetxt(folder / "m.vts", rows, fmt="%d")
    np.savetxt(folder / "n.vts", rows, fmt="%d")  # identity is the truth
    np.savetxt(folder / "n_short.vts", rows[:-3], fmt="%d")
    return folder, demo, name


def test_diagnose_prints_regions_orientation_and_truth(diag_files):
    folder, demo, _ = diag_files
    done = _run(
        "diagnose", "m.off", "n.off", "t.txt", "--truth", "m.vts", "n.vts", "--quiet", "-o", "r.html", cwd=folder
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "region 1:" in out and "-> " in out
    assert "orientation: " in out and "reversed: orientation kept" in out
    # the truth line: the planted patch is the only wrong part, so the score finds it
    line = next(x for x in out.splitlines() if x.startswith("ground truth at"))
    auc = float(line.rsplit(" ", 1)[1])
    assert auc > 0.9, line
    page = (folder / "r.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "data:image/png;base64," in page
    assert "<h2>Problem regions</h2>" in page and page.count("<tr><td>") >= 1


def test_diagnose_png_and_mirror_verdict(diag_files, tmp_path):
    folder, demo, _ = diag_files
    v = demo.source.vertices
    mirror = mw.nearest.nearest_neighbors(v, v * np.array([1, 1, -1]))
    mw.save_map(tmp_path / "mirror.txt", mirror)
    done = _run(
        "diagnose", folder / "m.off", folder / "m.off", tmp_path / "mirror.txt", "--quiet", "-o", tmp_path / "r.png"
    )
    assert done.returncode == 0, done.stderr
    assert "FLIPPED (mirrors the shape)" in done.stdout
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_diagnose_bad_input_is_one_line(diag_files):
    folder, _, _ = diag_files
    cases = [
        (["-o", "r.pdf"], "a diagnosis report is .png or .html"),
        (["--reverse", "short.txt"], "--reverse short.txt: has 10 entries but the target has"),
        (["--truth", "m.vts", "n_short.vts"], "the .vts files have"),
    ]
    for extra, message in cases:
        done = _run("diagnose", "m.off", "n.off", "t.txt", "--quiet", *extra, cwd=folder)
        assert done.returncode == 2, (extra, done.stdout)
        assert message in done.stderr, done.stderr
        assert "Traceback" not in done.stderr
        assert len([x for x in done.stderr.splitlines() if x.startswith("mapwidget: error")]) == 1


def test_diagnose_reverse_adds_round_trip(diag_files):
    folder, _, _ = diag_files
    done = _run("diagnose", "m.off", "n.off", "t.txt", "--reverse", "rev.txt", "--quiet", cwd=folder)
    assert done.returncode == 0, done.stderr
    assert "of the reverse map's" in done.stdout


def test_diagnose_report_shows_file_names_as_text(diag_files):
    import shutil

    folder, _, name = diag_files
    shutil.copy(folder / "m.off", folder / f"{name}.off")
    done = _run("diagnose", f"{name}.off", "n.off", "t.txt", "--quiet", "-o", "named.html", cwd=folder)
    assert done.returncode == 0, done.stderr
    page = (folder / "named.html").read_text()
    assert "&lt;img src=x onerror=alert(1)&gt;" in page
    assert "<img src=x" not in page


def test_up_takes_an_axis_or_a_direction_and_a_bad_one_is_refused_before_any_work(files):
    done = _run("analyze", "m.off", "n.off", "t0.txt", "--up", "0,1,0", "-o", "up.png", "--quiet", cwd=files)
    assert done.returncode == 0, done.stderr
    assert (files / "up.png").stat().st_size > 1000
    done = _run("analyze", "m.off", "n.off", "t0.txt", "--up", "north", "-o", "x.png", "--quiet", cwd=files)
    assert done.returncode == 2 and "up must be 'auto', one of +x, -x, +y, -y, +z, -z" in done.stderr
    assert not (files / "x.png").exists() and "singular values" not in done.stdout
