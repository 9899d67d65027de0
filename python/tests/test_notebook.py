"""examples/odu.ipynb runs from top to bottom (nbclient), so that it cannot rot."""

import shutil

import pytest


def test_the_odu_notebook_runs(root, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    work = tmp_path / "nb"
    work.mkdir()
    shutil.copy(root / "examples" / "odu.ipynb", work / "odu.ipynb")
    nb = nbformat.read(work / "odu.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(work)}})
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    figures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(figures) == 5, "Figs. 11-14 and the sweep"
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "status='ok'" in text and "within 0.05 g" in text
