"""fes.book.kernels: notebooks executed one after another on a reused kernel."""

from __future__ import annotations

import nbformat

from fes.book import kernels


def notebook(*sources: str):
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources],
                                    metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                           "language": "python"}})


def test_a_reused_kernel_keeps_no_variable_and_sets_each_notebooks_directory(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    first.mkdir()
    second.mkdir()
    items = [("one", first / "one.ipynb", notebook("import os, sys\nsecret = 42\nprint(os.getpid())")),
             ("two", second / "two.ipynb", notebook("import os\nprint(os.getpid())\nprint('secret' in dir())\nprint(os.getcwd())")),
             ("broken", first / "broken.ipynb", notebook("raise ValueError('on purpose')")),
             ("after", first / "after.ipynb", notebook("import os\nprint(os.getpid())"))]
    finished = []
    kernels.execute_notebooks(items, jobs=1, timeout=60, allow_errors=False, done=finished.append)
    by_name = {e.docname: e for e in finished}
    assert [e.docname for e in finished] == ["one", "two", "broken", "after"]
    text = {name: "".join(o.get("text", "") for c in e.notebook.cells for o in c.get("outputs", []))
            for name, e in by_name.items()}
    pid_one, pid_two = text["one"].split()[0], text["two"].split()[0]
    assert pid_one == pid_two, "the second notebook ran on the first one's kernel"
    assert text["two"].split()[1] == "False", "a variable of the last notebook survived"
    assert text["two"].split()[2] == str(second)
    assert by_name["broken"].error is not None and by_name["one"].error is None
    assert text["after"].split()[0] != pid_one, "a failed notebook's kernel was reused"
    assert [c.execution_count for c in by_name["two"].notebook.cells] == [1]
    # As jupyter-cache executes: no timing in the cells, so the cache matches the source.
    assert all("execution" not in c.metadata for e in finished for c in e.notebook.cells)


def test_an_executed_notebook_matches_its_source_in_jupyter_cache(tmp_path):
    """The build stores what these kernels execute in jupyter-cache, and myst-nb looks it up by
    the source notebook: if the two did not match, myst-nb would execute every notebook again."""
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    source = notebook("x = 1 + 1\nprint(x)")
    path = tmp_path / "page.ipynb"
    nbformat.write(source, path)
    executed = nbformat.read(path, as_version=4)
    kernels.execute_notebooks([("page", path, executed)], jobs=1, timeout=60,
                              allow_errors=False, done=lambda _: None)
    store = get_cache(str(tmp_path / "cache"))
    store.cache_notebook_bundle(CacheBundleIn(executed, str(path)), check_validity=False,
                                overwrite=True)
    assert store.match_cache_notebook(nbformat.read(path, as_version=4)) is not None


def test_a_figure_in_a_notebook_is_rendered_once(tmp_path):
    """plots.use_book_style leaves one full rendering per figure (the inline backend's PNG): no
    crop to the drawn extent and no redraw by pyplot's own hook after the cell."""
    # A rendering that completes: matplotlib's print_figure also starts one only to find its
    # renderer, and stops it before anything is drawn.
    counting = ("import matplotlib.backends.backend_agg as agg\n"
                "renders = []\n"
                "_draw = agg.FigureCanvasAgg.draw\n"
                "agg.FigureCanvasAgg.draw = lambda self: (_draw(self), renders.append(1))[0]\n"
                "import matplotlib.pyplot as plt\n"
                "from fes import plots\n"
                "plots.use_book_style()")
    drawing = "figure, axis = plt.subplots()\naxis.semilogx([1, 10, 100], [1, 2, 3])\naxis.set_title('t')"
    items = [("figure", tmp_path / "figure.ipynb", notebook(counting, drawing, "print(len(renders))"))]
    finished = []
    kernels.execute_notebooks(items, jobs=1, timeout=60, allow_errors=False, done=finished.append)
    cells = finished[0].notebook.cells
    assert finished[0].error is None
    assert any("image/png" in o.get("data", {}) for o in cells[1].outputs), "the figure was shown"
    assert "".join(o.get("text", "") for o in cells[2].outputs).split() == ["1"]
