"""hugsim.outputs: result directories and files never destroy what hugsim did not write,
replace an earlier result in one step, refuse a second writer, and clean up after a kill.

The marker's hashes are checked here with hashlib directly, not with the module's helper.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from hugsim.errors import OutputPathError
from hugsim.outputs import MARKER, read_marker, result_directory, result_file


def _write_result(out: Path, files: dict[str, str], kind: str = "run") -> None:
    with result_directory(out, kind=kind) as staged:
        for name, text in files.items():
            (staged / name).write_text(text)


def _is_whole(out: Path) -> bool:
    """The marker lists exactly the directory's files, each with its SHA-256."""
    marker = json.loads((out / MARKER).read_text())
    names = {p.name for p in out.iterdir()} - {MARKER}
    return names == set(marker["files"]) and all(
        hashlib.sha256((out / n).read_bytes()).hexdigest() == h
        for n, h in marker["files"].items())


def _siblings(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name != out.name)


def test_a_result_directory_is_written_whole_with_its_marker(tmp_path):
    out = tmp_path / "results" / "r"
    _write_result(out, {"a.txt": "one", "b.txt": "two"})
    assert _is_whole(out)
    marker = read_marker(out)
    assert marker["written_by"] == "hugsim" and marker["kind"] == "run"
    assert _siblings(out) == []  # no lock, no staging folder left


def test_an_earlier_result_is_replaced(tmp_path):
    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old", "gone.txt": "old"})
    _write_result(out, {"a.txt": "new"})
    assert (out / "a.txt").read_text() == "new" and not (out / "gone.txt").exists()
    assert _is_whole(out) and _siblings(out) == []


@pytest.mark.parametrize("layout", ["summary-mentions-hugsim", "extra-file", "extra-folder",
                                    "changed-file", "broken-marker"])
def test_a_directory_holding_what_hugsim_did_not_write_is_refused(tmp_path, layout):
    out = tmp_path / "proj"
    if layout == "summary-mentions-hugsim":
        out.mkdir()
        (out / "summary.json").write_text('{"hugsim_version": "0.1.0"}')
        (out / "src").mkdir()
        (out / "src" / "main.py").write_text("print(1)")
    else:
        _write_result(out, {"summary.json": "{}", "run.csv": "t\n0\n"})
        if layout == "extra-file":
            (out / "notes.txt").write_text("mine")
        elif layout == "extra-folder":
            (out / "analysis").mkdir()
        elif layout == "changed-file":
            (out / "run.csv").write_text("t\n0\n1\n")
        else:
            (out / MARKER).write_text("not json")
    before = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    ran = []
    with pytest.raises(OutputPathError, match="refusing to replace") as info:
        with result_directory(out, kind="run") as staged:
            ran.append(staged)
    assert ran == []  # refused before the work
    assert str(out) in str(info.value)
    after = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before and _siblings(out) == []


def test_a_failing_job_leaves_the_old_result_and_no_folders(tmp_path):
    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old"})
    with pytest.raises(RuntimeError, match="job failed"):
        with result_directory(out, kind="run") as staged:
            (staged / "a.txt").write_text("half")
            raise RuntimeError("job failed")
    assert (out / "a.txt").read_text() == "old" and _is_whole(out) and _siblings(out) == []
    deep = tmp_path / "x" / "y" / "r"
    with pytest.raises(RuntimeError):
        with result_directory(deep, kind="run"):
            raise RuntimeError("job failed")
    assert not (tmp_path / "x").exists()  # the folders made for it are gone again


def test_a_second_writer_is_refused_at_once(tmp_path):
    out = tmp_path / "r"
    with result_directory(out, kind="run") as staged:
        (staged / "a.txt").write_text("first")
        with pytest.raises(OutputPathError, match="another hugsim process"):
            with result_directory(out, kind="run"):
                pytest.fail("the second writer ran")
        code = subprocess.run(
            [sys.executable, "-c", textwrap.dedent(f"""
                from hugsim.outputs import result_directory
                from hugsim.errors import OutputPathError
                try:
                    with result_directory({str(out)!r}, kind="run"):
                        raise SystemExit(0)
                except OutputPathError:
                    raise SystemExit(7)
                """)], capture_output=True).returncode
        assert code == 7  # another process is refused too (flock)
    assert (out / "a.txt").read_text() == "first" and _siblings(out) == []


def test_leftovers_of_a_killed_job_are_removed_by_the_next(tmp_path):
    out = tmp_path / "r"
    script = textwrap.dedent(f"""
        import os
        from hugsim.outputs import result_directory
        with result_directory({str(out)!r}, kind="run") as staged:
            (staged / "partial.txt").write_text("half")
            os.kill(os.getpid(), 9)
        """)
    assert subprocess.run([sys.executable, "-c", script]).returncode == -9
    left = _siblings(out)
    assert left and all(name.startswith(".") for name in left)  # hidden, not result-like
    assert not out.exists()
    _write_result(out, {"a.txt": "new"})
    assert _is_whole(out) and _siblings(out) == []


def test_a_result_moved_aside_by_a_killed_swap_is_restored(tmp_path):
    """Where no atomic exchange exists the swap is two renames; a kill between them leaves
    the old result under a hidden name, which the next job puts back first."""
    from hugsim.outputs import _sibling

    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old"})
    os.rename(out, _sibling(out, "old-abc"))
    with pytest.raises(RuntimeError):
        with result_directory(out, kind="run"):
            assert (out / "a.txt").read_text() == "old"  # restored before the job
            raise RuntimeError("stop")
    assert (out / "a.txt").read_text() == "old" and _siblings(out) == []


def test_the_two_rename_swap_also_replaces(tmp_path, monkeypatch):
    import hugsim.outputs as outputs
    monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old"})
    _write_result(out, {"a.txt": "new"})
    assert (out / "a.txt").read_text() == "new" and _is_whole(out) and _siblings(out) == []


def test_files_added_while_the_job_ran_are_kept_and_so_is_the_new_result(tmp_path):
    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old"})
    with pytest.raises(OutputPathError, match="kept as") as info:
        with result_directory(out, kind="run") as staged:
            (staged / "a.txt").write_text("new")
            (out / "notes.txt").write_text("written during the run")
    assert (out / "notes.txt").read_text() == "written during the run"
    assert (out / "a.txt").read_text() == "old"
    kept = [p for p in tmp_path.iterdir() if ".new-" in p.name]
    assert len(kept) == 1 and (kept[0] / "a.txt").read_text() == "new"
    assert str(kept[0]) in str(info.value)


@pytest.mark.parametrize("case", ["symlink", "file", "cwd", "parent-is-file", "long-name"])
def test_unusable_directory_paths_are_refused_before_the_work(tmp_path, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "real").mkdir()
    (tmp_path / "file.txt").write_text("keep")
    out, message = {
        "symlink": (tmp_path / "link", "symbolic link"),
        "file": (tmp_path / "file.txt", "not a directory"),
        "cwd": (Path("."), "working directory"),
        "parent-is-file": (tmp_path / "file.txt" / "r", "is not a directory"),
        "long-name": (tmp_path / ("n" * 256), "at most 255"),
    }[case]
    if case == "symlink":
        (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(OutputPathError, match=message):
        with result_directory(out, kind="run"):
            pytest.fail("the job ran")
    assert (tmp_path / "file.txt").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "link") == ["file.txt",
                                                                              "real"]


def test_a_255_byte_name_is_written(tmp_path):
    out = tmp_path / ("n" * 255)
    _write_result(out, {"a.txt": "x"})
    assert _is_whole(out) and _siblings(out) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_an_unwritable_folder_is_refused_before_the_work(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(OutputPathError, match="not writable"):
            with result_directory(folder / "r", kind="run"):
                pytest.fail("the job ran")
    finally:
        folder.chmod(0o755)


# ----------------------------------------------------------------------------- files

def _ours(path: Path) -> bool:
    return path.read_text().startswith("OURS")


def test_a_file_replaces_only_a_recognised_file(tmp_path):
    out = tmp_path / "out.txt"
    out.write_text("precious user data")
    with pytest.raises(OutputPathError, match="not a test file written by hugsim"):
        with result_file(out, recognise=_ours, what="test file"):
            pytest.fail("the job ran")
    assert out.read_text() == "precious user data"
    out.write_text("OURS old")
    with result_file(out, recognise=_ours, what="test file") as staged:
        assert staged.suffix == ".txt" and staged.parent == tmp_path
        staged.write_text("OURS new")
    assert out.read_text() == "OURS new" and _siblings(out) == []


def test_a_failing_file_job_leaves_the_old_file(tmp_path):
    out = tmp_path / "out.txt"
    out.write_text("OURS old")
    with pytest.raises(RuntimeError):
        with result_file(out, recognise=_ours, what="test file") as staged:
            staged.write_text("OURS ha")
            raise RuntimeError("job failed")
    assert out.read_text() == "OURS old" and _siblings(out) == []


@pytest.mark.parametrize("case", ["directory", "symlink"])
def test_unusable_file_paths_are_refused(tmp_path, case):
    out = tmp_path / "out.nc"
    if case == "directory":
        out.mkdir()
    else:
        (tmp_path / "target.nc").write_text("OURS")
        out.symlink_to(tmp_path / "target.nc")
    with pytest.raises(OutputPathError, match="directory|symbolic link"):
        with result_file(out, recognise=_ours, what="test file"):
            pytest.fail("the job ran")
