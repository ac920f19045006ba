"""The server store (kb/remote.py) when things go wrong, and how
it names endpoints and sends credentials: against local stand-ins (a
closed port, a socket that never answers, a recording HTTP server)."""
from __future__ import annotations

import base64
import http.server
import json
import socket
import threading
import time

import pytest
from kb_support import free_port
from support import run_cli

from recompile.kb import KBError, open_kb
from recompile.kb.remote import Endpoints, endpoints_for



EMPTY = json.dumps({"head": {"vars": ["id", "kind", "latest", "description"]}, "results": {"bindings": []}})


class Recorder(http.server.BaseHTTPRequestHandler):
    """Answers every query with no rows, and records what it was sent."""

    seen: list

    def do_POST(self):  # noqa: N802 (http.server's name)
        body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
        self.seen.append((self.path, dict(self.headers), body))
        payload = EMPTY.encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/sparql-results+json")
        self.send_header("Content-Length", str(len(payload)))
        self.end_headers()
        self.wfile.write(payload)

    def log_message(self, *args):
        pass


@pytest.fixture
def recorder():
    seen: list = []
    handler = type("R", (Recorder,), {"seen": seen})
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}", seen
    server.shutdown()
    server.server_close()


@pytest.fixture
def silent_server():
    """A socket that accepts connections and never answers."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    yield f"http://127.0.0.1:{sock.getsockname()[1]}"
    sock.close()


def test_oxigraph_and_fuseki_endpoints_are_told_apart_by_the_path():
    assert endpoints_for("http://127.0.0.1:7878") == Endpoints(
        "http://127.0.0.1:7878/query", "http://127.0.0.1:7878/update", "http://127.0.0.1:7878/store")
    assert endpoints_for("http://kb.example:3030/robots/") == Endpoints(
        "http://kb.example:3030/robots/query", "http://kb.example:3030/robots/update",
        "http://kb.example:3030/robots/data")


def test_a_fuseki_dataset_is_queried_under_its_path(recorder):
    url, seen = recorder
    with open_kb(url + "/robots") as kb:
        assert kb.list() == []
    (path, headers, body), = seen
    assert path == "/robots/query" and headers["Content-Type"] == "application/sparql-query"
    assert b"SELECT" in body


@pytest.mark.timeout(60)
def test_a_server_that_is_down_is_an_error_naming_the_url(tmp_path):
    url = f"http://127.0.0.1:{free_port()}"
    res = run_cli("kb", "get", "a.b", "-o", str(tmp_path / "out"), "--kb", url, "--kb-timeout", "2")
    assert res.status == 1
    assert f"{url}/query: error: cannot reach the knowledge base server" in res.err and "[E0802]" in res.err
    assert not (tmp_path / "out").exists() and "Traceback" not in res.err


@pytest.mark.timeout(60)  # the server never answers: without --kb-timeout this would hang
def test_a_server_that_does_not_answer_times_out(silent_server, tmp_path):
    res = run_cli("kb", "list", "--kb", silent_server, "--kb-timeout", "1")
    assert res.status == 1
    assert f"{silent_server}/query: error: the knowledge base server did not answer within 1 s" in res.err
    assert "--kb-timeout" in res.err and res.out == ""


def test_credentials_come_from_the_environment_and_are_never_printed(recorder, monkeypatch):
    url, seen = recorder
    monkeypatch.setenv("RECOMPILE_KB_USER", "robot")
    monkeypatch.setenv("RECOMPILE_KB_PASSWORD", "s3cr3t-pw")
    res = run_cli("kb", "list", "--kb", url)
    assert res.status == 0
    assert seen[0][1]["Authorization"] == "Basic " + base64.b64encode(b"robot:s3cr3t-pw").decode()
    assert "s3cr3t-pw" not in res.out + res.err


def test_credentials_come_from_netrc(recorder, monkeypatch, tmp_path):
    url, seen = recorder
    monkeypatch.delenv("RECOMPILE_KB_USER", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    (tmp_path / ".netrc").write_text("machine 127.0.0.1 login robot password fromnetrc\n")
    (tmp_path / ".netrc").chmod(0o600)
    with open_kb(url) as kb:
        kb.list()
    assert seen[0][1]["Authorization"] == "Basic " + base64.b64encode(b"robot:fromnetrc").decode()


def test_a_password_in_the_url_is_refused_and_not_echoed():
    res = run_cli("kb", "list", "--kb", "http://robot:hunter2@127.0.0.1:9/")
    assert res.status == 1 and "hunter2" not in res.err and "RECOMPILE_KB_PASSWORD" in res.err
    with pytest.raises(KBError) as exc:
        open_kb("http://robot:hunter2@127.0.0.1:9/")
    assert "hunter2" not in exc.value.where + exc.value.message
