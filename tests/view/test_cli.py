"""``dermis view`` as a user runs it: prints its URL, serves, binds loopback unless told otherwise
and says so, stops on Ctrl-C (SIGINT) with one line and exit code 130; bad input is one line and
exit code 2."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from http.client import HTTPConnection
from pathlib import Path

DERMIS = Path(sys.executable).with_name("dermis")


def _start(*argv) -> subprocess.Popen:
    command = [str(DERMIS)] if DERMIS.exists() else [sys.executable, "-m", "dermis.cli.main"]
    return subprocess.Popen(
        [*command, "view", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ)
    )


def _url(process: subprocess.Popen) -> str:
    line = process.stdout.readline()
    assert line.startswith("dermis view: http://"), line
    return line.split()[2]


@contextmanager
def _viewer(*argv):
    """A running ``dermis view`` with these arguments and its URL; killed on the way out if it still runs."""
    process = _start(*argv)
    try:
        yield process, _url(process)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def _interrupt(process: subprocess.Popen) -> str:
    """Ctrl-C (SIGINT) the viewer; its stderr once it has exited."""
    process.send_signal(signal.SIGINT)
    return process.communicate(timeout=60)[1]


def test_serves_on_loopback_and_stops_cleanly_on_sigint():
    with _viewer("sphere", "--port", "0", "--no-browser") as (process, url):
        assert url.startswith("http://127.0.0.1:")
        host, port = url.removeprefix("http://").rstrip("/").split(":")
        deadline = time.monotonic() + 60
        while True:
            try:
                connection = HTTPConnection(host, int(port), timeout=10)
                connection.request("GET", "/api/scene")
                assert connection.getresponse().status == 200
                break
            except ConnectionRefusedError:
                assert time.monotonic() < deadline
                time.sleep(0.1)
        stderr = _interrupt(process)
    assert process.returncode == 130
    assert stderr.strip().splitlines() == ["dermis: interrupted"]
    with socket.socket() as probe:
        assert probe.connect_ex((host, int(port))) != 0  # nothing listens any more


def test_another_host_is_announced():
    with _viewer("sphere", "--port", "0", "--host", "0.0.0.0", "--no-browser") as (process, _):
        stderr = _interrupt(process)
    assert "listening on 0.0.0.0, reachable from other machines" in stderr


def test_a_bad_scene_or_a_busy_port_is_one_line_and_exit_2():
    process = _start("no-such-scene", "--no-browser")
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 2
    assert len(stderr.strip().splitlines()) == 1 and "unknown scene" in stderr
    with socket.create_server(("127.0.0.1", 0)) as busy:
        process = _start("sphere", "--port", str(busy.getsockname()[1]), "--no-browser")
        _, stderr = process.communicate(timeout=60)
    assert process.returncode == 2
    assert len(stderr.strip().splitlines()) == 1 and "cannot listen on 127.0.0.1" in stderr
