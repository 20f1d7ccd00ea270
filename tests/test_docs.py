"""The documentation site (make docs): it builds without a warning, and every module has its API page."""

import pkgutil
import subprocess
import sys
from pathlib import Path

import railmodel

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_every_module_has_an_api_page():
    modules = {m.name for m in pkgutil.walk_packages(railmodel.__path__, "railmodel.") if not m.name.endswith("__main__")}
    pages = {p.stem for p in (DOCS / "api").glob("*.md")}
    assert modules == pages, f"API pages missing: {sorted(modules - pages)}; stale: {sorted(pages - modules)}"
    listed = (DOCS / "api.md").read_text()
    assert all(f"api/{m}\n" in listed for m in modules)


def test_site_builds_without_warnings(tmp_path):
    """Sphinx with -W (a warning fails the build), into a temporary folder: the docs folder gets nothing."""
    before = sorted(p.relative_to(DOCS) for p in DOCS.rglob("*"))
    run = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W", "--keep-going", str(DOCS),
                          str(tmp_path / "html")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "html" / "index.html").is_file()
    assert (tmp_path / "html" / "api" / "railmodel.curving.html").is_file()
    assert sorted(p.relative_to(DOCS) for p in DOCS.rglob("*")) == before
