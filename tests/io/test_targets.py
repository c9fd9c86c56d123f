"""What a write does to what is already at the target: links are followed, devices written through,
nothing that is not a regular file is ever replaced by one."""

import os
import socket
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from dermis.cli.main import main
from dermis.errors import DermisError
from dermis.io import read_sidecar, read_texture, write_output, write_texture
from dermis.io.atomic import atomic_write_text
from dermis.io.npy import load_npy


def image(value=0.5):
    return np.full((4, 4, 3), value, dtype=np.float32)


def test_a_symlink_is_written_through_and_stays_a_link(tmp_path):
    (tmp_path / "store").mkdir()
    real = tmp_path / "store" / "lut.exr"
    write_texture(real, image(0.25))
    link = tmp_path / "link.exr"
    link.symlink_to(real)
    write_texture(link, image(0.75))
    assert link.is_symlink() and os.readlink(link) == str(real)
    np.testing.assert_array_equal(read_texture(real), image(0.75))  # the target got the bytes
    np.testing.assert_array_equal(read_texture(link), image(0.75))
    assert read_sidecar(link)["file"] == "lut.exr"  # the pair is the linked file and its sidecar
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["link.exr", "lut.exr", "lut.exr.json", "store"]


def test_a_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "table.json"
    link.symlink_to(tmp_path / "made.json")
    write_output(link, np.arange(6.0).reshape(2, 3))
    assert link.is_symlink() and (tmp_path / "made.json").is_file()
    np.testing.assert_array_equal(read_texture(link), np.arange(6.0, dtype=np.float32).reshape(1, 2, 3))


def test_a_symlink_loop_is_refused(tmp_path):
    (tmp_path / "a.exr").symlink_to(tmp_path / "b.exr")
    (tmp_path / "b.exr").symlink_to(tmp_path / "a.exr")
    with pytest.raises(DermisError, match="loops"):
        write_texture(tmp_path / "a.exr", image())
    assert all(p.is_symlink() for p in tmp_path.iterdir())


def test_a_fifo_is_written_through_without_a_sidecar(tmp_path):
    fifo = tmp_path / "pipe.npy"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    write_texture(fifo, image(0.75))
    reader.join(timeout=30)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    np.testing.assert_array_equal(load_npy(received[0]), image(0.75))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe.npy"]


def dev_entries():
    """Names in /dev that are not device nodes: what a write that missed its device would create."""
    return {entry.name for entry in os.scandir("/dev") if entry.is_file(follow_symlinks=False)}


def test_dev_null_stays_a_device_and_gets_no_sidecar():
    before, entries = os.stat("/dev/null"), dev_entries()
    assert stat.S_ISCHR(before.st_mode)
    write_texture("/dev/null", image(), format="exr-half")
    write_output("/dev/null", image(), "glsl")
    atomic_write_text("/dev/null", "text\n")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino
    assert dev_entries() == entries


def test_the_cli_writes_through_dev_null_and_a_symlink(tmp_path, capsys):
    entries = dev_entries()
    assert main(["bake", "transmittance", "--size", "8", "--format", "exr", "-o", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert dev_entries() == entries
    real = tmp_path / "real.exr"
    real.write_bytes(b"old")
    link = tmp_path / "t.exr"
    link.symlink_to(real)
    assert main(["bake", "transmittance", "--size", "8", "-o", str(link)]) == 0, capsys.readouterr().err
    assert link.is_symlink()
    assert read_texture(link).shape == (1, 8, 3)


@pytest.mark.parametrize("kind", ["folder", "socket"])
def test_what_is_not_a_file_or_stream_is_refused(tmp_path, kind):
    target = tmp_path / "t.exr"
    if kind == "folder":
        target.mkdir()
    else:
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(target))
    try:
        with pytest.raises(DermisError, match="folder|socket"):
            write_texture(target, image())
        assert stat.S_ISDIR(os.lstat(target).st_mode) if kind == "folder" else stat.S_ISSOCK(os.lstat(target).st_mode)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["t.exr"]
    finally:
        if kind == "socket":
            server.close()


def test_a_replaced_file_keeps_its_permissions(tmp_path):
    target = tmp_path / "lut.exr"
    write_texture(target, image(0.25))
    os.chmod(target, 0o600)
    write_texture(target, image(0.75))
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o600


def test_a_new_file_follows_the_umask(tmp_path):
    previous = os.umask(0o027)
    try:
        write_texture(tmp_path / "lut.exr", image())
    finally:
        os.umask(previous)
    assert stat.S_IMODE(os.stat(tmp_path / "lut.exr").st_mode) == 0o640


@pytest.mark.parametrize("length", [251, 300])
def test_names_too_long_for_the_file_system_are_one_error_and_leave_nothing(tmp_path, length):
    name = "x" * (length - 4) + ".exr"  # 251: the texture fits in 255 bytes, its sidecar does not
    with pytest.raises(DermisError, match="file name is .* bytes and file systems allow 255"):
        write_texture(tmp_path / name, image())
    assert list(tmp_path.iterdir()) == []


def test_a_name_just_within_the_limit_is_written(tmp_path):
    name = "y" * 246 + ".exr"  # the sidecar's name is 255 bytes; the temporary names are shorter
    write_texture(tmp_path / name, image())
    assert sorted(len(p.name) for p in tmp_path.iterdir()) == [250, 255]


def test_dev_full_reports_a_full_device():
    entries = dev_entries()
    with pytest.raises(DermisError, match="No space left on device"):
        write_texture("/dev/full", image(), format="exr-half")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)
    assert dev_entries() == entries


def test_dev_stdout_reaches_a_pipe():
    code = (
        "import numpy as np; from dermis.io import write_texture; "
        "write_texture('/dev/stdout', np.ones((2, 2, 3)), format='npy')"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120)
    assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(load_npy(result.stdout), np.ones((2, 2, 3), np.float32))


def test_other_character_devices_are_refused(tmp_path):
    node = tmp_path / "random.exr"
    try:
        os.mknod(node, 0o600 | stat.S_IFCHR, os.makedev(1, 8))  # what /dev/random is
    except OSError as error:
        pytest.skip(f"cannot create a device node here: {error.strerror}")
    with pytest.raises(DermisError, match=r"character device \(1, 8\) that dermis does not write to"):
        write_texture(node, image())
    assert stat.S_ISCHR(os.lstat(node).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["random.exr"]


def test_a_symlink_without_a_suffix_is_written_through_not_renamed(tmp_path):
    """-o /dev/stdout with stdout redirected to a file is a link without a suffix: it is written
    through as named, never turned into a new '<link>.exr' beside the link (that was /dev/stdout.exr)."""
    links = tmp_path / "links"
    links.mkdir()
    real = tmp_path / "captured.bin"
    real.write_bytes(b"")
    (links / "out").symlink_to(real)
    write_texture(links / "out", image(0.75), format="exr-float")
    assert sorted(p.name for p in links.iterdir()) == ["out"]
    assert real.read_bytes().startswith(b"\x76\x2f\x31\x01")  # OpenEXR's magic number
    with open(real, "wb") as captured:
        done = subprocess.run(
            [sys.executable, "-m", "dermis.cli.main", "bake", "preintegrated", "--size", "8x4", "--format", "npy"]
            + ["-o", str(links / "out")],
            stdout=captured,
            stderr=subprocess.PIPE,
            timeout=120,
        )
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in links.iterdir()) == ["out"]
    assert load_npy(real.read_bytes()).shape == (4, 8, 3)
