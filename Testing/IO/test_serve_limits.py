"""``python -m raf serve`` under hostile clients: half-sent requests cannot hold more threads
than ``--workers`` and are dropped after ``--timeout``; a request trickled a byte at a time
still runs out of time; clients that disconnect mid-download cost one log line each, never a
traceback; the server keeps serving throughout.
"""

import os
import re
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"))


def start(tmp_path, *args):
    store = tmp_path / "s.raf"
    store.mkdir()
    (store / "raf.json").write_text('{"format": "raf-store", "format_version": 1, "entries": []}')
    (store / "big.f32").write_bytes(os.urandom(8 * 1024 * 1024))
    web = tmp_path / "web"
    web.mkdir()
    (web / "index.html").write_text("<html>viewer</html>")
    p = subprocess.Popen([sys.executable, "-m", "raf", "serve", str(store), "--port", "0",
                          "--web-root", str(web), *map(str, args)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    line = p.stdout.readline()
    port = int(re.search(r"http://localhost:(\d+)/", line).group(1))
    return p, port


def get(port, path="/", timeout=10):
    with urllib.request.urlopen("http://127.0.0.1:%d%s" % (port, path), timeout=timeout) as r:
        return r.status, r.read()


def threads_of(pid):
    return len(os.listdir("/proc/%d/task" % pid))


def stop(p):
    p.terminate()
    try:
        _, err = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
    return err


def test_half_sent_requests_are_bounded_and_time_out(tmp_path):
    p, port = start(tmp_path, "--workers", 4, "--timeout", 1.5)
    try:
        assert get(port)[0] == 200
        base = threads_of(p.pid)
        held = []
        for _ in range(60):
            s = socket.create_connection(("127.0.0.1", port))
            s.sendall(b"GET /index.html HTTP/1.1\r\nHost: x")  # and never finish
            held.append(s)
        time.sleep(0.5)
        assert threads_of(p.pid) <= base + 4, "one thread per connection again"
        # Beyond the workers, connections are refused at once, not queued without bound.
        try:
            status = get(port, timeout=5)[0]
        except urllib.error.HTTPError as exc:
            status = exc.code
        assert status in (200, 503)
        # A request trickled a byte at a time runs out of time too.
        trickle = socket.create_connection(("127.0.0.1", port))
        time.sleep(2.5)  # the held ones have timed out by now
        assert get(port)[0] == 200
        start_t = time.monotonic()
        closed = False
        for ch in b"GET /index.html HTTP/1.1\r\nX-Slow: " + b"a" * 200:
            try:
                trickle.sendall(bytes([ch]))
            except OSError:
                closed = True
                break
            if time.monotonic() - start_t > 4:
                break
            time.sleep(0.05)
        if not closed:  # the server must have hung up on it by now (1.5 s for the request)
            trickle.settimeout(3)
            try:
                closed = trickle.recv(100) == b""
            except ConnectionError:
                closed = True
        assert closed, "a trickled request outlived the request timeout"
        for s in held + [trickle]:
            s.close()
        assert get(port)[0] == 200
    finally:
        err = stop(p)
    assert "Traceback" not in err, err


def test_clients_that_go_away_cost_one_line(tmp_path):
    p, port = start(tmp_path)
    try:
        for _ in range(20):
            s = socket.create_connection(("127.0.0.1", port))
            s.sendall(b"GET /store/big.f32 HTTP/1.1\r\nHost: x\r\n\r\n")
            s.recv(1000)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\1\0\0\0\0\0\0\0")  # RST
            s.close()
        time.sleep(1.0)
        status, body = get(port, "/store/big.f32", timeout=30)
        assert status == 200 and len(body) == 8 * 1024 * 1024
    finally:
        err = stop(p)
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) <= 20, err
    assert all(ln.startswith("raf serve: 127.0.0.1:") for ln in lines), err


def test_many_clients_at_once_are_served(tmp_path):
    p, port = start(tmp_path, "--workers", 8)
    results = []

    def one():
        for _ in range(5):
            try:
                results.append(get(port, "/index.html")[0])
            except urllib.error.HTTPError as exc:
                results.append(exc.code)

    try:
        workers = [threading.Thread(target=one) for _ in range(20)]
        for w in workers:
            w.start()
        for w in workers:
            w.join(60)
        assert len(results) == 100 and set(results) <= {200, 503}
        assert results.count(200) >= 50
    finally:
        err = stop(p)
    assert "Traceback" not in err, err
