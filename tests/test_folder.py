"""Output folders: staging on the target's own file system, the fallback that copies in
place, stale staging of killed runs, and targets that cannot be written, found before
any solve."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_io import make_result

from planner.cli import main
from planner.errors import InputError
from planner.export import OUTPUT_FILES, write_outputs
from planner.export.folder import MARKER_PREFIX, Staging, check_output_folder, staging_parent

ROOT = Path(__file__).resolve().parents[1]
RETIME = ROOT / "scenarios" / "retime.yaml"


def dead_pid() -> int:
    """The id of a process that has ended (a child that was waited for)."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def written(out: Path) -> set[str]:
    return {p.name for p in out.iterdir()}


def test_moves_across_file_systems_fall_back_to_copying_in_place(chula2, tmp_path,
                                                                 monkeypatch):
    """Every rename between two folders fails as between two file systems (EXDEV): the
    files still arrive, complete, with no staging, part or marker left."""
    real_rename, real_replace = os.rename, os.replace

    def cross(real):
        def move(src, dst, *args, **kwargs):
            if Path(src).parent != Path(dst).parent:
                raise OSError(errno.EXDEV, os.strerror(errno.EXDEV), str(src))
            return real(src, dst, *args, **kwargs)
        return move

    monkeypatch.setattr(os, "rename", cross(real_rename))
    monkeypatch.setattr(os, "replace", cross(real_replace))
    copies = []
    real_copy_in = Staging._copy_in
    monkeypatch.setattr(Staging, "_copy_in",
                        lambda self, names: copies.append(names) or real_copy_in(self, names))
    out = tmp_path / "out"
    for rate in (10, 20):  # a new folder, then over an earlier result
        files = write_outputs(make_result(chula2), out, animation=False, rate=rate)
        assert written(out) == set(OUTPUT_FILES) - {"animation.html"}
        assert [p.name for p in files] == sorted(written(out))
        rows = (out / "trajectory.csv").read_text().splitlines()
        assert len(rows) == 1 + (int(1.234 * rate) + 1) + 1  # header, grid, the end
    assert written(tmp_path) == {"out"}
    # the first write renamed its staging folder within one parent; the second, staged
    # inside the target (no rename reaches it from outside), had to copy
    assert len(copies) == 1


def test_a_bind_mounted_output_folder(chula2, tmp_path):
    """``--out`` on a mount point: the files are staged inside it (a rename from its
    parent would cross the mount), and a read-only mount is refused before solving."""
    source, target = tmp_path / "source", tmp_path / "target"
    source.mkdir()
    target.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("a bind mount needs root and mount(8)")
    made = subprocess.run(["mount", "--bind", str(source), str(target)], capture_output=True)
    if made.returncode != 0:
        pytest.skip(f"mount --bind is not permitted here: {made.stderr.decode().strip()}")
    try:
        assert staging_parent(target) == target
        write_outputs(make_result(chula2), target, animation=False)
        write_outputs(make_result(chula2), target, animation=False)  # over a result
        assert written(source) == set(OUTPUT_FILES) - {"animation.html"}
        subprocess.run(["mount", "-o", "remount,bind,ro", str(target)], check=True)
        with pytest.raises(InputError, match="Read-only file system"):
            check_output_folder(target)
    finally:
        subprocess.run(["umount", str(target)], check=True)
    assert written(tmp_path) == {"source", "target"}
    assert written(target) == set()


def test_stale_staging_of_dead_runs_is_removed(chula2, tmp_path):
    out = tmp_path / "out"
    write_outputs(make_result(chula2), out, animation=False)
    dead, alive = dead_pid(), os.getppid()
    stale = [tmp_path / f".out.tmp-{dead}-abcd1234", tmp_path / f".out.old-{dead}-abcd",
             out / f".planner-tmp-{dead}-ffff"]
    for folder in stale:
        folder.mkdir()
        (folder / "trajectory.csv").write_text("half\n")
    (out / f"{MARKER_PREFIX}{dead}").write_text("trajectory.csv\n")
    (out / f".trajectory.csv.part-{dead}").write_text("half\n")
    (tmp_path / f".planner-probe-{dead}-abcd").mkdir()
    mine = out / f".notes.part-{dead}"  # not a file the planner writes: left alone
    mine.write_text("mine\n")
    kept = tmp_path / f".out.tmp-{alive}-abcd1234"  # a run still going: left alone
    kept.mkdir()
    other = tmp_path / f".other.tmp-{dead}-abcd1234"  # another target's: left alone
    other.mkdir()
    write_outputs(make_result(chula2), out, animation=False)
    assert written(tmp_path) == {"out", kept.name, other.name}
    assert written(out) == set(OUTPUT_FILES) - {"animation.html"} | {mine.name}


def test_an_existing_folder_that_cannot_be_written_is_found_before_solving(
        tmp_path, capsys, monkeypatch):
    """The staging place is tried before the solve: when making a folder there fails,
    the plan stops with exit 2 before it starts (solving is made to fail loudly)."""
    out = tmp_path / "out"
    out.mkdir()
    real_mkdtemp = __import__("tempfile").mkdtemp

    def refuse(*args, dir=None, **kwargs):
        if dir is not None and Path(dir) in (out, tmp_path):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(dir))
        return real_mkdtemp(*args, dir=dir, **kwargs)

    def no_solving(*args, **kwargs):
        raise AssertionError("solved before the output folder was checked")

    monkeypatch.setattr("tempfile.mkdtemp", refuse)
    monkeypatch.setattr("planner.cli.plan.plan", no_solving)
    assert main(["plan", str(RETIME), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("planner: error: --out: cannot") and "Permission denied" in err
    assert written(tmp_path) == {"out"} and written(out) == set()
