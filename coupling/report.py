"""``dynapave report``: execute the report notebooks and render them as HTML.

    dynapave report [--out DIR] [--full] [--notebooks DIR] [--timeout S]

Without ``--full`` the notebooks run in reduced-size mode (``DYNAPAVE_QUICK=1``:
7 slabs, 3 years, two fault levels; minutes), with ``--full`` at the paper's size
(20 slabs, 15 years; tens of minutes). Each executed notebook is written to
``DIR/<name>.ipynb`` and ``DIR/<name>.html``, with ``DIR/index.html`` linking them.
HTML comes from nbconvert when it is installed, else from a small built-in renderer
(markdown as text with headings, code, text outputs and PNG figures).
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
import time
from pathlib import Path

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_OUT = "dynapave-report"
QUICK_ENV = "DYNAPAVE_QUICK"


def default_notebook_dir() -> Path:
    """The repository's ``notebooks/`` folder: next to the ``coupling`` package (a
    checkout or an editable install), else ``notebooks/`` in the current folder (an
    installed package carries no notebooks: run from the repository)."""
    beside = Path(__file__).resolve().parent.parent / "notebooks"
    return beside if beside.is_dir() else Path.cwd() / "notebooks"


def notebook_paths(folder: str | os.PathLike | None = None) -> list[Path]:
    """The report notebooks of ``folder`` in order (``NN_name.ipynb``)."""
    folder = Path(folder) if folder is not None else default_notebook_dir()
    if not folder.is_dir():
        raise ValueError(
            f"notebooks = {str(folder)!r}: not a folder (run from the repository, whose "
            "notebooks/ holds the reports, or pass --notebooks DIR)"
        )
    paths = sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith("."))
    if not paths:
        raise ValueError(f"notebooks = {str(folder)!r}: no .ipynb files in it")
    return paths


def execute_notebook(path: str | os.PathLike, *, quick: bool = True, timeout: float = 1800):
    """Run ``path`` with a real Jupyter kernel (nbclient) in its own folder; return the
    executed notebook. ``quick`` sets ``DYNAPAVE_QUICK`` for the kernel."""
    import nbformat
    from nbclient import NotebookClient

    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    old = os.environ.get(QUICK_ENV)
    os.environ[QUICK_ENV] = "1" if quick else "0"  # the kernel inherits the environment
    try:
        client = NotebookClient(
            nb,
            timeout=timeout,
            kernel_name="python3",
            resources={"metadata": {"path": str(path.parent)}},
        )
        client.execute()
    finally:
        if old is None:
            os.environ.pop(QUICK_ENV, None)
        else:
            os.environ[QUICK_ENV] = old
    return nb


# --------------------------------------------------------------------------- HTML

_CSS = (
    "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.45}"
    "pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:85%}"
    "pre.code{border-left:3px solid #8ab}img{max-width:100%}"
    "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em}"
)


def _inline(text: str) -> str:
    text = html.escape(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return text


def markdown_to_html(src: str) -> str:
    """Headings, paragraphs, pipe tables, bold and code spans: enough for these reports."""
    out, para, rows = [], [], []

    def flush():
        if para:
            out.append("<p>" + _inline(" ".join(para)) + "</p>")
            para.clear()
        if rows:
            body = [r for r in rows if not re.fullmatch(r"\|?[\s:|-]+\|?", r)]
            cells = [[_inline(c.strip()) for c in r.strip().strip("|").split("|")] for r in body]
            head = "".join(f"<th>{c}</th>" for c in cells[0])
            rest = "".join(
                "<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in cells[1:]
            )
            out.append(f"<table><tr>{head}</tr>{rest}</table>")
            rows.clear()

    for line in src.splitlines():
        m = re.match(r"(#{1,6})\s+(.*)", line)
        if m:
            flush()
            n = len(m.group(1))
            out.append(f"<h{n}>{_inline(m.group(2))}</h{n}>")
        elif line.lstrip().startswith("|"):
            if para:
                flush()
            rows.append(line)
        elif not line.strip():
            flush()
        else:
            if rows:
                flush()
            para.append(line.strip())
    flush()
    return "\n".join(out)


def _output_html(output) -> str:
    kind = output.get("output_type")
    if kind == "stream":
        return f"<pre>{html.escape(output.get('text', ''))}</pre>"
    if kind == "error":
        tb = "\n".join(output.get("traceback", []))
        tb = re.sub(r"\x1b\[[0-9;]*m", "", tb)
        return f"<pre style='color:#a00'>{html.escape(tb)}</pre>"
    data = output.get("data", {})
    if "image/png" in data:
        png = data["image/png"].replace("\n", "")
        return f"<img src='data:image/png;base64,{png}'>"
    if "text/html" in data:
        return data["text/html"]
    if "text/markdown" in data:
        return markdown_to_html(data["text/markdown"])
    if "text/plain" in data:
        return f"<pre>{html.escape(data['text/plain'])}</pre>"
    return ""


def notebook_to_html(nb, title: str) -> str:
    """HTML of an executed notebook: nbconvert's when installed, else the built-in one."""
    try:
        from nbconvert import HTMLExporter
    except ImportError:
        HTMLExporter = None
    if HTMLExporter is not None:
        body, _ = HTMLExporter().from_notebook_node(nb)
        return body
    parts = [f"<!doctype html><meta charset='utf-8'><title>{html.escape(title)}</title>"]
    parts.append(f"<style>{_CSS}</style>")
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            parts.append(markdown_to_html(cell.source))
        elif cell.cell_type == "code":
            parts.append(f"<pre class='code'>{html.escape(cell.source)}</pre>")
            parts.extend(_output_html(o) for o in cell.get("outputs", []))
    return "\n".join(parts)


def build_report(
    out_dir: str | os.PathLike = DEFAULT_OUT,
    *,
    full: bool = False,
    notebooks: str | os.PathLike | None = None,
    timeout: float = 3600,
    progress=print,
) -> list[Path]:
    """Execute every report notebook and write ``.ipynb`` and ``.html`` into ``out_dir``.

    Returns the files written. A notebook that fails is still written (with the
    error in its output) and the failure is raised after the index is written."""
    import nbformat

    paths = notebook_paths(notebooks)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written, failed, links = [], [], []
    for path in paths:
        t0 = time.perf_counter()
        progress(f"executing {path.name} ({'full' if full else 'quick'} mode)")
        try:
            nb = execute_notebook(path, quick=not full, timeout=timeout)
            status = "ok"
        except Exception as err:  # CellExecutionError carries the cell's traceback
            nb = getattr(err, "nb", None) or nbformat.read(path, as_version=4)
            failed.append(f"{path.name}: {str(err).strip().splitlines()[-1] if str(err) else err}")
            status = "FAILED"
        ipynb = out / path.name
        nbformat.write(nb, ipynb)
        page = out / (path.stem + ".html")
        page.write_text(notebook_to_html(nb, path.stem), encoding="utf-8")
        written += [ipynb, page]
        dt = time.perf_counter() - t0
        name = html.escape(path.stem)
        links.append(f"<li><a href='{page.name}'>{name}</a> ({status}, {dt:.0f} s)")
        progress(f"  {status} in {dt:.0f} s -> {page}")
    index = out / "index.html"
    mode = "full-size" if full else "quick (reduced-size)"
    index.write_text(
        f"<!doctype html><meta charset='utf-8'><title>dynapave report</title>"
        f"<style>{_CSS}</style><h1>dynapave report, {mode} mode</h1><ul>{''.join(links)}</ul>",
        encoding="utf-8",
    )
    written.append(index)
    if failed:
        raise RuntimeError("notebooks failed: " + "; ".join(failed))
    return written


def cmd_report(args) -> int:
    try:
        files = build_report(
            args.out,
            full=args.full,
            notebooks=args.notebooks,
            timeout=args.timeout,
            progress=lambda m: print(m, file=sys.stderr, flush=True),
        )
    except ValueError as err:
        print(f"dynapave: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RuntimeError as err:
        print(f"dynapave: error: {err}", file=sys.stderr)
        return EXIT_FAILURE
    for f in files:
        print(f"wrote {f}", file=sys.stderr)
    return EXIT_OK


def add_report_parser(sub) -> argparse.ArgumentParser:
    """Add ``report`` to the ``dynapave`` sub-commands."""
    p = sub.add_parser(
        "report",
        help="execute the notebooks reproducing the paper and render HTML reports",
        description="Execute the report notebooks (quick mode unless --full) and write "
        "each as .ipynb and .html into DIR, with DIR/index.html.",
    )
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output ({DEFAULT_OUT})")
    p.add_argument(
        "--full", action="store_true", help="paper size: 20 slabs, 15 years (tens of minutes)"
    )
    p.add_argument("--notebooks", metavar="DIR", help="notebook folder (default: notebooks/)")
    p.add_argument(
        "--timeout", type=float, default=3600, metavar="S", help="per-cell time limit (3600 s)"
    )
    p.set_defaults(func=cmd_report)
    return p
