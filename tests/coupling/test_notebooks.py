"""The report notebooks run end to end with a real Jupyter kernel (nbclient), in the
reduced-size mode (DYNAPAVE_QUICK=1), and ``dynapave report`` renders them."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

from coupling import report

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
VERDICTS = {"agrees", "same trend, different magnitude", "differs"}


def test_the_report_notebooks_are_committed_without_outputs():
    assert [p.name[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04", "05", "06", "07"]
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        for cell in nb.cells:
            if cell.cell_type == "code":
                assert cell.execution_count is None, path.name
                assert cell.outputs == [], path.name


def _outputs_text(nb) -> str:
    parts = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream":
                parts.append(out["text"])
            parts.append(out.get("data", {}).get("text/markdown", ""))
    return "\n".join(parts)


#: the notebooks run here with the paper preset (``dynapave report --preset paper``) only,
#: the others with the practice defaults, and the base case's (01, the report's first page)
#: with both: both presets' runs through the notebooks' code. 03 and 07 sweep trucks,
#: suspensions and fleets over twenty-odd runs, each truck with its own contact states on
#: the practice preset's tensionless foundation (80 s more CPU each)
PAPER_PRESET = {"03_vehicle_parameters", "07_traffic"}
RUNS = [
    (p, preset)
    for p in NOTEBOOKS
    for preset in ("practice", "paper")
    if (preset == "paper") == (p.stem in PAPER_PRESET) or p.stem == "01_base_case"
]


@pytest.mark.slow
@pytest.mark.parametrize(("path", "preset"), RUNS, ids=[f"{p.stem}-{s}" for p, s in RUNS])
def test_notebook_executes_in_quick_mode(path, preset):
    # raises on a failing cell
    nb = report.execute_notebook(path, quick=True, timeout=600, preset=preset)
    text = _outputs_text(nb)
    assert "QUICK (reduced-size) mode" in text  # the kernel saw DYNAPAVE_QUICK=1
    assert f"{preset} preset" in text  # and DYNAPAVE_PRESET
    # the summary table: one row per verdict, every verdict one of the computed words
    table = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    assert table[0] == "| paper finding | dynapave result | agrees? |"
    rows = table[1:]
    assert rows, "no verdict rows"
    for row in rows:
        assert row.rstrip(" |").split("| ")[-1].strip() in VERDICTS, row
    # every verdict printed has its criterion beside it
    assert text.count("  criterion: ") == len(rows)
    # the figures were drawn
    pngs = [o for c in nb.cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert pngs


def _markdown_notebook():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell(
            "# Title\n\nsome **bold** `x<1`\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n"
            "- first *point*\n- see [the paper](https://doi.org/10.0/x)\n\n$\\sigma = M/S$"
        ),
        nbformat.v4.new_code_cell("print(1 < 2)"),
    ]
    return nb


def test_html_keeps_headings_tables_lists_links_emphasis_and_latex():
    """nbconvert's page: what the old built-in renderer dropped survives."""
    html = report.notebook_to_html(_markdown_notebook(), "01_tiny")
    assert "<title>01_tiny</title>" in html
    assert '<h1 id="Title">Title' in html
    assert "<strong>bold</strong>" in html and "<code>x&lt;1</code>" in html
    assert "<th>a</th>" in html and "<td>1</td>" in html and "<td>2</td>" in html
    assert "<li>first <em>point</em></li>" in html  # a list item with emphasis
    assert '<a href="https://doi.org/10.0/x">the paper</a>' in html
    assert "$\\sigma = M/S$" in html  # left for MathJax to typeset
    assert '<span class="o">&lt;</span>' in html  # the code cell, highlighted and escaped


def test_html_is_made_without_the_network(monkeypatch):
    """The page is produced offline (MathJax is only referenced by URL)."""
    import socket

    def no_network(*args, **kwargs):
        raise OSError("network used while rendering")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)
    html = report.notebook_to_html(_markdown_notebook(), "01_tiny")
    assert "<li>first <em>point</em></li>" in html


def test_report_without_nbconvert_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setattr(report, "REPORT_PACKAGES", ("nbformat", "no_such_package_xyz"))
    with pytest.raises(ImportError, match=r"no_such_package_xyz.*dynapave\[report\]"):
        report.build_report(tmp_path / "out", notebooks=tmp_path, progress=lambda m: None)
    assert not (tmp_path / "out").exists()


def test_build_report_executes_and_renders(tmp_path):
    """A two-cell notebook: the kernel gets DYNAPAVE_QUICK, HTML holds outputs and figure."""
    src = tmp_path / "nbs"
    src.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# Tiny report"),
        nbformat.v4.new_code_cell("import os\nprint('quick =', os.environ['DYNAPAVE_QUICK'])"),
        nbformat.v4.new_code_cell(
            "%matplotlib inline\nimport matplotlib.pyplot as plt\nplt.plot([0, 1]); plt.show()"
        ),
    ]
    nbformat.write(nb, src / "01_tiny.ipynb")
    out = tmp_path / "out"
    files = report.build_report(out, full=False, notebooks=src, progress=lambda m: None)
    assert {f.name for f in files} == {"01_tiny.ipynb", "01_tiny.html", "index.html"}
    page = (out / "01_tiny.html").read_text()
    assert "quick = 1" in page
    assert "data:image/png;base64," in page or "image/png" in page
    executed = nbformat.read(out / "01_tiny.ipynb", as_version=4)
    assert executed.cells[1].outputs[0]["text"].strip() == "quick = 1"
    files = report.build_report(out, full=True, notebooks=src, progress=lambda m: None)
    assert "quick = 0" in (out / "01_tiny.html").read_text()


def test_build_report_failing_notebook_is_written_and_reported(tmp_path):
    src = tmp_path / "nbs"
    src.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("raise ValueError('boom 42')")]
    nbformat.write(nb, src / "01_bad.ipynb")
    with pytest.raises(RuntimeError, match="01_bad.ipynb"):
        report.build_report(tmp_path / "out", notebooks=src, progress=lambda m: None)
    assert "boom 42" in (tmp_path / "out" / "01_bad.html").read_text()
    written = nbformat.read(tmp_path / "out" / "01_bad.ipynb", as_version=4)
    (error,) = written.cells[0].outputs  # the executed cell, its traceback kept
    assert error["output_type"] == "error" and error["evalue"] == "boom 42"


def test_report_bad_folder_names_it(tmp_path):
    with pytest.raises(ValueError, match="no .ipynb"):
        report.notebook_paths(tmp_path)
    with pytest.raises(ValueError, match="not a folder"):
        report.notebook_paths(tmp_path / "missing")


def test_installed_package_finds_the_notebooks_of_the_current_folder(tmp_path, monkeypatch):
    from coupling import report

    site = tmp_path / "site-packages" / "coupling"
    site.mkdir(parents=True)
    monkeypatch.setattr(report, "__file__", str(site / "report.py"))  # no notebooks beside
    monkeypatch.chdir(tmp_path)
    assert report.default_notebook_dir() == tmp_path / "notebooks"
    with pytest.raises(ValueError, match="run from the repository"):
        report.notebook_paths()
    (tmp_path / "notebooks").mkdir()
    (tmp_path / "notebooks" / "01_x.ipynb").write_text("{}")
    assert report.notebook_paths() == [tmp_path / "notebooks" / "01_x.ipynb"]
