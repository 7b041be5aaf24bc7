"""Every answer right or refused (issue #20): inputs that gave a wrong answer without a word, or a misleading message.

Each refusal is read back, and nothing is computed or written after it.
"""

import csv
import re
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets

from helpers import run_cli

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def noniso(data):
    folder = data / "tosca_noniso"
    if not folder.is_dir():
        pytest.skip("needs the shared data: tosca_noniso is not in MAPWIDGET_DATA")
    return folder


def _shuffled(shape, seed):
    """The same mesh with its vertices in a random order (as a file from another tool may have them)."""
    order = np.random.default_rng(seed).permutation(shape.n_vertices)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    return mw.Shape(shape.vertices[order], inverse[shape.faces], name=shape.name), order, inverse


# -- 1. the index base of a map file ------------------------------------------------------------
def test_a_0_based_map_read_as_1_based_is_refused_with_the_base_that_fits(noniso, tmp_path):
    # BIM maps are 0-based; this one has no 0, so base=1 used to pass (median score 14, one region of 100 %)
    path = noniso / "maps" / "bim" / "8_gorilla_03_8_man_03.map"
    source, target = mw.load_shape(noniso / "8_gorilla_03.off"), mw.load_shape(noniso / "8_man_03.off")
    assert np.loadtxt(path, dtype=np.int64).min() > 0  # both readings are maps
    with pytest.raises(
        ValueError,
        match=r"read with base=1, \d+% of adjacent source vertices .* the file is 0-based; load it with base=0",
    ):
        mw.load_map(path, base=1, source=source, target=target)
    t = mw.load_map(path, base=0, source=source, target=target)
    assert t.size == source.n_vertices
    out = tmp_path / "r.html"
    done = run_cli(
        "diagnose", noniso / "8_gorilla_03.off", noniso / "8_man_03.off", path, "--base", "1", "--quiet", "-o", out
    )
    assert done.returncode == 2 and "load it with --base 0" in done.stderr and not out.exists()
    assert "median score" not in done.stdout  # refused before any work


def test_a_1_based_map_read_as_0_based_is_refused(data):
    folder = data / "tosca5k"
    source, target = mw.load_shape(folder / "cat0.off"), mw.load_shape(folder / "cat1.off")
    with pytest.raises(ValueError, match="the file is 1-based; load it with base=1"):
        mw.load_map(folder / "maps" / "wks_direct" / "cat0_cat1.map", base=0, source=source, target=target)


def test_every_real_map_read_with_its_own_base_passes(data):
    """The 56 real maps of the shared data, each with the base its README states: none refused."""
    cases = [
        (data / "tosca5k", "wks_direct", 1),
        (data / "tosca_noniso", "bim", 0),
        (data / "tosca_noniso", "bcicp", 1),
    ]
    shapes, seen = {}, 0
    for folder, method, base in cases:
        for path in sorted((folder / "maps" / method).glob("*.map")):
            stem = path.stem
            cut = stem.index("_8_", 1) + 1 if stem.startswith("8_") else stem.index("_") + 1
            names = stem[: cut - 1], stem[cut:]
            for n in names:
                if n not in shapes:  # each mesh read once (setdefault would read it for every map)
                    shapes[n] = mw.load_shape(folder / f"{n}.off")
            pair = [shapes[n] for n in names]
            t = mw.load_map(path, base=base, source=pair[0], target=pair[1])
            assert t.size == pair[0].n_vertices
            seen += 1
    assert seen == 56


def test_a_0_based_vts_is_refused_where_it_matters(noniso, tmp_path):
    """On a mesh whose vertex order is not spatially coherent, a .vts off by one names unrelated points."""
    source = mw.load_shape(noniso / "8_woman_03.off")
    target, order, inverse = _shuffled(mw.load_shape(noniso / "8_woman_04.off"), 0)
    a, b = mw.load_vts(noniso / "corres" / "8_woman_03.vts"), mw.load_vts(noniso / "corres" / "8_woman_04.vts")
    b = inverse[b - 1] + 1  # the truth, in the shuffled order
    keep = (a > 1) & (b > 1)  # 0-based files without a 0
    np.savetxt(tmp_path / "s.vts", a[keep] - 1, fmt="%d")
    np.savetxt(tmp_path / "t.vts", b[keep] - 1, fmt="%d")
    with pytest.raises(ValueError, match="the files are 0-based; add 1 to every index"):
        mw.map_from_vts(tmp_path / "s.vts", tmp_path / "t.vts", source.n_vertices, source, target=target)
    # the right files pass, and without the shapes nothing is checked (as before)
    np.savetxt(tmp_path / "s1.vts", a[keep], fmt="%d")
    np.savetxt(tmp_path / "t1.vts", b[keep], fmt="%d")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mw.MapWarning)  # a few rows name one vertex twice in these files
        t, mask = mw.map_from_vts(
            tmp_path / "s1.vts", tmp_path / "t1.vts", source.n_vertices, source, target=target, fill=False
        )
    assert mask.sum() == np.unique(a[keep]).size and (t[~mask] == -1).all()


def test_evaluate_refuses_a_row_read_with_the_wrong_base(noniso, tmp_path):
    rows = [
        {
            "source": "8_gorilla_03.off",
            "target": "8_man_03.off",
            "map": "maps/bim/8_gorilla_03_8_man_03.map",
            "base": "1",
        }
    ]
    pairs = tmp_path / "pairs.csv"
    with open(pairs, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows({k: (str(noniso / v) if k != "base" else v) for k, v in r.items()} for r in rows)
    results, _ = mw.evaluate(pairs, cache=True, progress=False)
    assert results[0]["status"] == "failed" and "load it with base=0" in results[0]["error"]


# -- 2. an indicator that does not exist ---------------------------------------------------------
def test_an_indicator_beyond_k_is_refused_in_the_same_words_everywhere(tmp_path):
    demo = datasets.demo_pair(subdivisions=3)
    a = mw.analyze_map(demo.source, demo.target, demo.map, k=30)
    words = "indicator 40 does not exist at the scale k = 30"
    for call in (
        lambda: a.indicators(40),
        lambda: mw.plot_analysis(a, index=40),
        lambda: mw.save_html(a, tmp_path / "x.html", index=40),
        lambda: mw.save_ply(tmp_path / "x.ply", a, index=40),
    ):
        with pytest.raises(ValueError, match=words):
            call()
    assert not (tmp_path / "x.html").exists() and not (tmp_path / "x.ply").exists()
    demo.source.to_trimesh().export(tmp_path / "m.off")
    demo.target.to_trimesh().export(tmp_path / "n.off")
    mw.save_map(tmp_path / "t.txt", demo.map)
    done = run_cli("analyze", "m.off", "n.off", "t.txt", "--index", "40", "-o", "f.png", "--quiet", cwd=tmp_path)
    assert done.returncode == 2 and words in done.stderr and "singular values" not in done.stdout
    assert not (tmp_path / "f.png").exists()


# -- 3. STL with an index map: in tests/test_bad_input.py; the command line -----------------------
def test_an_stl_mesh_with_an_index_map_is_refused_on_the_command_line(tmp_path):
    demo = datasets.demo_pair(subdivisions=3)
    demo.source.to_trimesh().export(tmp_path / "m.stl")
    demo.target.to_trimesh().export(tmp_path / "n.off")
    mw.save_map(tmp_path / "t.txt", demo.map)
    done = run_cli("analyze", "m.stl", "n.off", "t.txt", "--quiet", "--no-cache", cwd=tmp_path)
    assert done.returncode == 2 and "STL mesh whose corners were merged" in done.stderr
    assert "singular values" not in done.stdout
    assert len([x for x in done.stderr.splitlines() if x.startswith("mapwidget: error")]) == 1


# -- 4. ranking: mirrored and unclear maps after every other ---------------------------------------
def test_the_orientation_verdict_has_a_margin():
    from mapwidget.orientation import ORIENTATION_BAND, orientation_verdict

    low, high = ORIENTATION_BAND
    assert orientation_verdict(0.0) == orientation_verdict(low) == "kept"
    assert orientation_verdict(0.498) == "unclear"  # half the triangles reversed is not "kept"
    assert orientation_verdict(high + 1e-9) == "mirrored"


def test_rank_rows_ranks_in_tiers_kept_then_unclear_then_mirrored():
    """A mirrored map is certainly globally wrong, an unclear one may be right: unclear ranks before
    mirrored even with a worse score; within a tier the score decides."""
    rows = [
        {"status": "ok", "median_score": 0.2, "verdict": "mirrored"},
        {"status": "failed", "median_score": None},
        {"status": "ok", "median_score": 0.9, "verdict": "kept"},
        {"status": "ok", "median_score": 0.3, "verdict": "unclear"},
        {"status": "ok", "median_score": 0.5, "verdict": "kept"},
    ]
    ranked = mw.evaluation.rank_rows(rows)
    assert [r["rank"] for r in ranked] == [4, None, 2, 3, 1]
    assert [r["tier"] for r in ranked] == ["3 mirrored or turned", None, "1 kept", "2 unclear", "1 kept"]


def test_evaluate_ranks_mirrored_maps_last_and_says_what_the_score_cannot_see(noniso, tmp_path):
    corres = noniso / "corres"
    rows = []
    for a, b in (("8_man_04", "8_man_03"), ("8_woman_04", "8_woman_03")):
        rows.append(dict(source=f"{a}.off", target=f"{b}.off", map=f"maps/bim/{a}_{b}.map", base="0"))
    for a, b in (("8_man_03", "8_man_04"), ("8_woman_03", "8_woman_04")):
        rows.append(dict(source=f"{a}.off", target=f"{b}.off", map=f"maps/bim/{a}_{b}.map", base="0"))
        # the mirrored truth as a map: low distortion, every landmark on the wrong side
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", mw.MapWarning)  # a few rows name one vertex twice in these files
            mirror, _ = mw.map_from_vts(
                corres / f"{a}.vts",
                corres / f"{b}.sym.vts",
                mw.load_shape(noniso / f"{a}.off").n_vertices,
                noniso / f"{a}.off",
            )
        mw.save_map(tmp_path / f"{a}_mirror.map", mirror)
        rows.append(dict(source=f"{a}.off", target=f"{b}.off", map=str(tmp_path / f"{a}_mirror.map"), base="0"))
    for r in rows:
        stem = r["source"][:-4]
        r.update(truth_source=str(corres / f"{stem}.vts"), truth_target=str(corres / f"{r['target'][:-4]}.vts"))
        for key in ("source", "target", "map"):
            r[key] = str(noniso / r[key])
    pairs = tmp_path / "pairs.csv"
    with open(pairs, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = tmp_path / "results"
    done = run_cli("evaluate", pairs, "--output", out, "--quiet")
    assert done.returncode == 0, done.stderr
    summary = list(csv.DictReader(open(out / "summary.csv")))
    assert list(summary[0])[:3] == ["line", "rank", "tier"]
    flagged = [r for r in summary if r["tier"] != "1 kept"]
    kept = [r for r in summary if r["tier"] == "1 kept"]
    # the two mirrored truths, and the BIM maps between the women, half turns (front and back swapped)
    assert sorted(r["map"].rsplit("/", 1)[-1] for r in flagged) == [
        "8_man_03_mirror.map",
        "8_woman_03_8_woman_04.map",
        "8_woman_03_mirror.map",
        "8_woman_04_8_woman_03.map",
    ]
    turned = [r for r in flagged if r["turned"]]
    assert len(turned) == 2 and all(r["turned"] == "front and back" and r["verdict"] == "kept" for r in turned)
    assert max(int(r["rank"]) for r in kept) < min(int(r["rank"]) for r in flagged)
    assert {r["tier"] for r in flagged} <= {"2 unclear", "3 mirrored or turned"}
    report = (out / "report.html").read_text()
    assert "turn it half round" in report and "three tiers by orientation" in report
    assert "in tiers: orientation kept, then unclear, then mirrored or turned" in done.stdout
    # the correlation is said with what its sign means (the first tier has too few maps for its own)
    assert "rank correlation (Spearman) of the median score with the true mean error: " in done.stdout
    assert "maps with ground truth: positive, " in done.stdout or "maps with ground truth: negative, " in done.stdout
    assert "[turned: front and back swapped]" in done.stdout


# -- 5. "largest" is the largest region ---------------------------------------------------------------
def test_the_summary_names_the_largest_region():
    demo = datasets.demo_pair(subdivisions=3)
    d = mw.diagnose_map(demo.source, demo.target, demo.map)
    assert len(d.regions) >= 2
    largest = max(r.area_fraction for r in d.regions)
    assert f"(largest {100 * largest:.1f}%)" in d.summary()


# -- 6.-8. messages of the command line ------------------------------------------------------------
@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("answers")
    demo = datasets.demo_pair(subdivisions=3)
    demo.source.to_trimesh().export(folder / "m.off")
    demo.target.to_trimesh().export(folder / "n.off")
    mw.save_map(folder / "t.txt", demo.map)
    np.savetxt(folder / "two.txt", np.column_stack([demo.map, demo.map]), fmt="%d")
    return folder


def test_a_report_in_a_missing_folder_names_the_report(files):
    done = run_cli("diagnose", "m.off", "n.off", "t.txt", "--quiet", "-o", "missing-folder/x.html", cwd=files)
    assert done.returncode == 2 and "--output missing-folder/x.html: the folder" in done.stderr
    assert "x.png" not in done.stderr


def test_save_names_the_file_it_writes(files):
    done = run_cli("analyze", "m.off", "n.off", "t.txt", "--quiet", "--save", "out.txt", cwd=files)
    assert done.returncode == 2 and "--save out.txt: an analysis is saved as a .npz file" in done.stderr
    assert not (files / "out.txt").exists() and not (files / "out.txt.npz").exists()
    assert "singular values" not in done.stdout
    done = run_cli("analyze", "m.off", "n.off", "t.txt", "--quiet", "--save", "out.npz", cwd=files)
    assert done.returncode == 0 and "saved to out.npz" in done.stdout and (files / "out.npz").exists()


def test_help_says_each_default_once_and_what_the_files_are():
    for command in ("analyze", "diagnose", "evaluate", "demo"):
        text = subprocess.run(
            ["python", "-m", "mapwidget", command, "--help"], capture_output=True, text=True, check=True
        ).stdout
        flat = " ".join(text.split())
        assert "(default: None)" not in flat and not re.search(r"\(default: [^)]*\) \(default:", flat), command
    text = subprocess.run(["python", "-m", "mapwidget", "evaluate", "--help"], capture_output=True, text=True).stdout
    example = next(line for line in text.splitlines() if "mapwidget evaluate pairs.csv" in line)
    assert example.strip() == "mapwidget evaluate pairs.csv --output results --jobs 2"  # not run into the next sentence
    assert "header row" in text and "1-based .vts" in text
    text = subprocess.run(["python", "-m", "mapwidget", "diagnose", "--help"], capture_output=True, text=True).stdout
    assert "1-based vertex indices" in " ".join(text.split())


# -- 9. warnings of parallel workers reach the user as the others do --------------------------------
def test_evaluate_warnings_are_the_same_lines_with_jobs(files):
    pairs = files / "pairs.csv"
    with open(pairs, "w", newline="") as fh:
        fh.write("source,target,map\n" + "m.off,n.off,two.txt\n" * 3)
    lines = {}
    for jobs in ("1", "2"):
        done = run_cli("evaluate", pairs, "--output", files / f"out{jobs}", "--jobs", jobs, "--quiet", "--no-report")
        assert done.returncode == 0, done.stderr
        lines[jobs] = [x for x in done.stderr.splitlines() if x.strip()]
    assert lines["1"] == lines["2"], lines
    columns = [x for x in lines["2"] if "the map file has 2 columns" in x]
    assert len(columns) == 1 and columns[0].endswith(f"(in 3 rows: lines 2, 3, 4 of {pairs})")  # once per run
    assert all(x.startswith("mapwidget: warning: ") and " rows: lines " in x for x in lines["2"])
    assert not any("warnings.warn" in x or "MapWarning" in x for x in lines["2"])


# -- 10. the conformal figure's titles --------------------------------------------------------------
def test_the_conformal_figure_titles_do_not_overlap(tmp_path):
    import matplotlib.pyplot as plt

    demo = datasets.demo_pair(subdivisions=3)
    ins = mw.MapInspector(demo.source, demo.target, demo.map, k=10, k_max=20, operator="conformal")
    for end in ("stretch", "shrink"):  # the shrink end's label is the long one
        ins.end = end
        fig = ins.save_png(tmp_path / f"{end}.png")
        try:
            fig.canvas.draw()
            renderer = fig.canvas.get_renderer()
            boxes = [ax.title.get_window_extent(renderer) for ax in fig.axes if ax.get_title()]
            assert len(boxes) == 3
            for i, a in enumerate(boxes):
                for b in boxes[i + 1 :]:
                    assert not a.overlaps(b), (end, a, b)
        finally:
            plt.close(fig)


# -- 11.-12. the repository as a newcomer finds it -------------------------------------------------
def test_the_readme_pictures_have_one_script_and_the_demo_figure_is_ignored():
    assert (ROOT / "scripts" / "readme_pictures.py").exists()
    done = subprocess.run(["git", "check-ignore", "-q", "demo.png"], cwd=ROOT)
    assert done.returncode == 0, "the README's first command writes demo.png: .gitignore must ignore it"
