"""Execute the notebooks of docs/ and store them with their outputs, so that they show their figures as stored.

    python docs/data/execute_notebooks.py        # (make notebooks)

Each notebook runs top to bottom in a fresh ``python3`` kernel with docs/ as
its working directory, as tests/test_notebooks.py runs it; the figure files
it writes go to a temporary folder (``RAILMODEL_NOTEBOOK_OUT``), not into
the repository. Rerun it after a change that moves a figure.
"""

import os
import sys
import tempfile
from pathlib import Path

import nbformat
from nbclient import NotebookClient

DOCS = Path(__file__).resolve().parents[1]
NOTEBOOKS = ("compare_couplers.ipynb", "quick_assessment.ipynb")


def main():
    with tempfile.TemporaryDirectory() as out:
        os.environ["RAILMODEL_NOTEBOOK_OUT"] = out
        for name in NOTEBOOKS:
            path = DOCS / name
            nb = nbformat.read(path, as_version=4)
            NotebookClient(nb, timeout=180, kernel_name="python3", resources={"metadata": {"path": str(DOCS)}}).execute()
            nbformat.write(nb, path)
            print(f"executed and stored {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
