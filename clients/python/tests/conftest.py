"""Fixtures of the client's tests: the real `pitwall serve` on a free loopback port with a fresh
database, a bearer token and the synthetic lap-time maps of the API conformance test
(tests/openapi/conformance.py, whose setup functions these reuse), so that no map takes hours.

    /usr/bin/python3 -m pytest clients/python/tests --pitwall build/release/cli/pitwall \
        --synthetic-map build/release/tests/openapi_synthetic_map
"""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

CLIENT_DIR = Path(__file__).resolve().parents[1]
REPO = CLIENT_DIR.parents[1]
sys.path.insert(0, str(CLIENT_DIR))  # the package as checked out
sys.path.insert(0, str(REPO / "tests" / "openapi"))
import conformance as oc  # noqa: E402  (the path above first)

TOKEN = "client-test-token"


def pytest_addoption(parser):
    parser.addoption("--pitwall", required=True, help="the pitwall binary")
    parser.addoption("--synthetic-map", required=True, help="the openapi_synthetic_map tool")


class Server:
    """A running `pitwall serve`: its URL, token and the environment it (and the CLI) runs in."""

    def __init__(self, pitwall, env, tmp, name, *flags):
        self.pitwall = pitwall
        self.env = env
        self.port = oc.free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.token = TOKEN
        self.log_path = os.path.join(tmp, f"{name}.log")
        self._log = open(self.log_path, "wb")
        cmd = [pitwall, "serve", "--host", "127.0.0.1", "--port", str(self.port), "--db",
               os.path.join(tmp, f"{name}.db"), "--token", TOKEN, "--quiet", *flags]
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT)
        if not oc.wait_ready(oc.Client("127.0.0.1", self.port), self.proc, 20):
            self.stop()
            raise RuntimeError(f"pitwall serve not ready within 20 s; log: {self.log_path}")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()


@pytest.fixture(scope="session")
def setup(request):
    """(pitwall binary, environment with only the synthetic maps, temporary folder)."""
    pitwall = os.path.abspath(request.config.getoption("--pitwall"))
    tool = os.path.abspath(request.config.getoption("--synthetic-map"))
    tmp = tempfile.mkdtemp(prefix="pitwall-client-")
    env, synthetic = oc.synthetic_maps_env(tmp, tool)
    assert "nominal" in synthetic
    yield pitwall, env, tmp
    if request.session.testsfailed:
        print(f"\nserver logs and databases kept in {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)


@pytest.fixture(scope="session")
def server(setup):
    """The server the tests share: two workers, the default queue."""
    pitwall, env, tmp = setup
    s = Server(pitwall, env, tmp, "server", "--workers", "2")
    yield s
    s.stop()


@pytest.fixture(scope="session")
def overloaded_server(setup):
    """A server with one worker and a queue of one: a third concurrent solve is refused with
    503 and Retry-After (5 s, the server's value)."""
    pitwall, env, tmp = setup
    s = Server(pitwall, env, tmp, "overload", "--workers", "1", "--queue-limit", "1")
    yield s
    s.stop()
