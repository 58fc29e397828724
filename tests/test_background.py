"""Work in a forked child: the file appears, the child's exception reaches the caller,
and without fork the same happens in the caller itself."""

from __future__ import annotations

import pytest

from planner.export import background


def _write(path, text):
    path.write_text(text)


def _fail(path):
    raise OSError(28, "No space left on device", str(path))


@pytest.mark.parametrize("fork", ["1", ""])
def test_the_job_writes_its_file(tmp_path, monkeypatch, fork):
    monkeypatch.setenv("PLANNER_NO_FORK", "" if fork else "1")
    if fork and not background.can_fork():
        pytest.skip("this process cannot fork (threads running)")
    assert fork or not background.can_fork()
    job = background.start(_write, tmp_path / "a.txt", "hello")
    job.wait()
    assert (tmp_path / "a.txt").read_text() == "hello"


@pytest.mark.parametrize("fork", ["1", ""])
def test_the_childs_exception_is_raised_by_wait(tmp_path, monkeypatch, fork):
    monkeypatch.setenv("PLANNER_NO_FORK", "" if fork else "1")
    job = background.start(_fail, tmp_path / "b.txt")
    with pytest.raises(OSError) as info:
        job.wait()
    assert info.value.errno == 28
    assert not (tmp_path / "b.txt").exists()
