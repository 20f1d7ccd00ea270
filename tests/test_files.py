"""Atomic writes (railmodel.files): a file is replaced whole or left as it was."""

import pytest

from railmodel.files import atomic_path, write_text


def test_a_finished_write_replaces_the_file(tmp_path):
    target = tmp_path / "summary.csv"
    target.write_text("old\n")
    write_text(target, "new\n")
    assert target.read_text() == "new\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.csv"]  # no temporary file left


def test_an_interrupted_write_leaves_the_file_and_no_temporary(tmp_path):
    target = tmp_path / "sweep.nc"
    target.write_text("complete\n")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed mid-write")
    assert target.read_text() == "complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["sweep.nc"]
