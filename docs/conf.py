"""Sphinx configuration of railmodel's documentation site (``make docs``: docs/_build/html)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

project = "railmodel"
author = "railmodel developers"
copyright = "2026, railmodel developers"

extensions = [
    "myst_nb",  # Markdown pages (MyST) and the stored notebooks, not executed again
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # numpydoc-style docstrings
]
nb_execution_mode = "off"  # the notebooks are stored executed (docs/data/execute_notebooks.py)
myst_heading_anchors = 3
exclude_patterns = ["_build", "data/notebook_sweep", "data/time_series", "**.ipynb_checkpoints"]
# each object on its own module's page: a package's re-exports (its __all__) are not documented twice
autodoc_default_options = {"members": True, "ignore-module-all": True}


html_theme = "alabaster"
#: napoleon turns each References section into citations that nothing in the text cites
suppress_warnings = ["myst.header", "ref.citation"]
