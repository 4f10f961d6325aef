"""The machine description that bench and experiment outputs carry."""

import json
from pathlib import Path

import numpy as np
import pytest

from sonobot.utils.timing import CPU_FLAGS, PACKAGES, machine, write_json


def test_machine_names_the_versions_a_trajectory_depends_on():
    m = machine()
    assert set(m["packages"]) == set(PACKAGES)
    assert m["packages"]["numpy"] == np.__version__ and m["packages"]["pybullet"] is not None
    assert set(m["cpu_flags"]) <= set(CPU_FLAGS) and m["cores"] >= 1 and m["cpu"]
    assert json.loads(json.dumps(m)) == m  # it goes into JSON files as it is


def test_write_json_replaces_the_file_whole_and_leaves_nothing_beside_it(tmp_path, monkeypatch):
    path = tmp_path / "deep" / "out.json"
    write_json(path, {"a": 1})
    write_json(path, {"b": [1.5, None]})
    assert json.loads(path.read_text()) == {"b": [1.5, None]}
    assert [p.name for p in path.parent.iterdir()] == ["out.json"]

    real_write = Path.write_text

    def disk_full(self, text, *args, **kwargs):  # half the text written, then the failure
        real_write(self, text[: len(text) // 2])
        raise OSError("disk full")

    monkeypatch.setattr(Path, "write_text", disk_full)
    with pytest.raises(OSError, match="disk full"):
        write_json(path, {"c": 3})
    assert json.loads(path.read_text()) == {"b": [1.5, None]}  # the old file as it was, nothing left beside it
    assert [p.name for p in path.parent.iterdir()] == ["out.json"]


def test_check_writable_refuses_what_cannot_be_written_and_writes_nothing(tmp_path):
    from sonobot.utils.timing import check_writable, check_writable_folder

    (tmp_path / "file").write_text("x")
    check_writable(tmp_path / "new" / "deeper" / "out.json", "--json")  # creatable: fine, nothing made
    check_writable(tmp_path / "file", "--json")
    check_writable_folder(tmp_path / "runs" / "a", "--run-dir")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"] and (tmp_path / "file").read_text() == "x"
    for call, path, match in ((check_writable, tmp_path, "is a folder"), (check_writable, tmp_path / "file" / "x.json", "is a file"),
                              (check_writable_folder, tmp_path / "file", "is a file"), (check_writable, "", "empty")):
        with pytest.raises(ValueError, match=match):
            call(path, "--opt")
    check_writable(None, "--json")
