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
from hugsim.outputs import MARKER, REGISTRY, read_marker, result_directory, result_file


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
    """Where no atomic exchange exists the swap is two renames; a process killed between
    them leaves the old result under a hidden name its journal lists, which the next job
    puts back first."""
    out = tmp_path / "r"
    _write_result(out, {"a.txt": "old"})
    script = textwrap.dedent(f"""
        import os
        import hugsim.outputs as outputs
        outputs._exchange = lambda a, b: False
        real = os.rename
        def rename(a, b):
            real(a, b)
            if str(a) == {str(out)!r}:  # the old result is aside, the new not yet in place
                os.kill(os.getpid(), 9)
        outputs.os.rename = rename
        with outputs.result_directory({str(out)!r}, kind="run") as staged:
            (staged / "a.txt").write_text("new")
        """)
    assert subprocess.run([sys.executable, "-c", script]).returncode == -9
    assert not out.exists()  # killed between the renames
    with pytest.raises(RuntimeError):
        with result_directory(out, kind="run"):
            assert (out / "a.txt").read_text() == "old"  # restored before the job
            raise RuntimeError("stop")
    assert (out / "a.txt").read_text() == "old" and _is_whole(out) and _siblings(out) == []


def test_a_user_file_named_like_a_staging_file_is_never_removed(tmp_path):
    """Leftovers are what a killed job's journal lists, not whatever matches a pattern."""
    from hugsim.outputs import _sibling

    out = tmp_path / "r"
    mine = [_sibling(out, "tmp-mine"), _sibling(out, "old-mine"), _sibling(out, "tmp-x.nc")]
    for path in mine:
        path.write_text("user data")
    _write_result(out, {"a.txt": "one"})
    _write_result(out, {"a.txt": "two"})
    with result_file(tmp_path / "r.nc", kind="test file") as staged:
        staged.write_text("x")
    assert all(path.read_text() == "user data" for path in mine)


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

def _record(folder: Path) -> dict:
    return json.loads((folder / REGISTRY).read_text())["files"]


def test_a_file_is_recorded_by_its_hash(tmp_path):
    out = tmp_path / "out.txt"
    with result_file(out, kind="test file") as staged:
        assert staged.suffix == ".txt" and staged.parent == tmp_path
        staged.write_text("first")
    entry = _record(tmp_path)["out.txt"]
    assert entry["sha256"] == hashlib.sha256(b"first").hexdigest()
    assert entry["kind"] == "test file"
    assert _siblings(out) == [REGISTRY]  # no lock, no staging file left


def test_a_file_replaces_only_an_unchanged_file_hugsim_wrote_as_that_kind(tmp_path):
    out = tmp_path / "out.txt"
    out.write_text("precious user data")  # not hugsim's
    with pytest.raises(OutputPathError, match="hugsim did not write it.*--force"):
        with result_file(out, kind="test file"):
            pytest.fail("the job ran")
    assert out.read_text() == "precious user data"
    with result_file(out, kind="test file", force=True) as staged:  # asked for
        staged.write_text("ours")
    with result_file(out, kind="test file") as staged:  # ours, unchanged: replaced
        staged.write_text("ours again")
    assert out.read_text() == "ours again"
    with pytest.raises(OutputPathError, match="is a test file that hugsim wrote, not a "
                                              "other file"):
        with result_file(out, kind="other file"):
            pytest.fail("the job ran")
    out.write_text("ours again, edited")  # a hugsim file the user changed
    with pytest.raises(OutputPathError, match="has changed since hugsim wrote it"):
        with result_file(out, kind="test file"):
            pytest.fail("the job ran")
    assert out.read_text() == "ours again, edited"


def test_a_derived_name_is_replaced_only_from_the_same_source(tmp_path):
    out = tmp_path / "id.nc"
    with result_file(out, kind="test file", source="A", source_label="a/run.nc") as staged:
        staged.write_text("from A")
    with result_file(out, kind="test file", source="A", source_label="a/run.nc") as staged:
        staged.write_text("from A again")
    with pytest.raises(OutputPathError, match=r"another input \(a/run.nc\), not of this"):
        with result_file(out, kind="test file", source="B"):
            pytest.fail("the job ran")
    assert out.read_text() == "from A again"


def test_a_file_changed_during_the_job_is_kept_and_so_is_the_new_file(tmp_path):
    out = tmp_path / "out.txt"
    with result_file(out, kind="test file") as staged:
        staged.write_text("ours")
    with pytest.raises(OutputPathError, match="kept as"):
        with result_file(out, kind="test file") as staged:
            staged.write_text("new")
            out.write_text("edited while the job ran")
    assert out.read_text() == "edited while the job ran"
    assert [p.read_text() for p in tmp_path.glob("out.new-*.txt")] == ["new"]


def test_leftovers_of_a_killed_file_job_are_removed_by_the_next(tmp_path):
    out = tmp_path / "out.nc"
    script = textwrap.dedent(f"""
        import os
        from hugsim.outputs import result_file
        with result_file({str(out)!r}, kind="test file") as staged:
            staged.write_text("half")
            os.kill(os.getpid(), 9)
        """)
    assert subprocess.run([sys.executable, "-c", script]).returncode == -9
    assert not out.exists() and len(_siblings(out)) == 2  # the lock (journal), the staged
    with result_file(out, kind="test file") as staged:
        staged.write_text("whole")
    assert out.read_text() == "whole" and _siblings(out) == [REGISTRY]


@pytest.mark.parametrize("when", ["before", "after"])
def test_a_kill_around_the_files_rename_leaves_one_the_next_job_replaces(tmp_path, when):
    """The record is written before the rename (accepting the old file and the new) and
    after it: killed on either side, the file in place is whole and still hugsim's."""
    out = tmp_path / "out.txt"
    with result_file(out, kind="test file") as staged:
        staged.write_text("old")
    script = textwrap.dedent(f"""
        import os
        import hugsim.outputs as outputs
        real = os.replace
        def replace(a, b):
            if str(b) != {str(out)!r}:
                return real(a, b)
            if {when!r} == "after":
                real(a, b)
            os.kill(os.getpid(), 9)
        outputs.os.replace = replace
        with outputs.result_file({str(out)!r}, kind="test file") as staged:
            staged.write_text("new")
        """)
    assert subprocess.run([sys.executable, "-c", script]).returncode == -9
    assert out.read_text() == {"before": "old", "after": "new"}[when]
    with result_file(out, kind="test file") as staged:  # no --force needed
        staged.write_text("next")
    assert out.read_text() == "next" and _siblings(out) == [REGISTRY]
    assert set(_record(tmp_path)["out.txt"]) >= {"sha256", "kind"}
    assert "replacing_sha256" not in _record(tmp_path)["out.txt"]


def test_a_failing_file_job_leaves_the_old_file(tmp_path):
    out = tmp_path / "out.txt"
    with result_file(out, kind="test file") as staged:
        staged.write_text("old")
    with pytest.raises(RuntimeError):
        with result_file(out, kind="test file") as staged:
            staged.write_text("ha")
            raise RuntimeError("job failed")
    assert out.read_text() == "old" and _siblings(out) == [REGISTRY]


@pytest.mark.parametrize("case", ["directory", "symlink", "long-path", "long-folder"])
def test_unusable_file_paths_are_refused(tmp_path, case):
    out = tmp_path / "out.nc"
    if case == "directory":
        out.mkdir()
    elif case == "symlink":
        (tmp_path / "target.nc").write_text("theirs")
        out.symlink_to(tmp_path / "target.nc")
    elif case == "long-path":  # every name fits, the whole path does not (PATH_MAX)
        out = tmp_path.joinpath(*["d" * 250] * 17, "out.nc")
    else:
        out = tmp_path / ("d" * 300) / "out.nc"
    with pytest.raises(OutputPathError, match="directory|symbolic link|bytes long"):
        with result_file(out, kind="test file", force=True):
            pytest.fail("the job ran")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        {"directory": ["out.nc"], "symlink": ["out.nc", "target.nc"]}.get(case, []))
