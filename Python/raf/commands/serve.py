"""``python -m raf serve STORE [--port P]``: the web viewer and a store, on this computer.

Serves the static viewer (``Web/dist/`` of this checkout, or ``--web-root``) at ``/`` and the
store's files at ``/store/``, and prints the address to open. Only files are served (no
directory listings, nothing outside the two folders), with ``Cache-Control: no-cache`` so that a
store that a simulation is still filling is read afresh. The server listens on 127.0.0.1 unless
``--host`` says otherwise; Ctrl+C stops it. See ``docs/web.md``.

Connections are served by a bounded pool of ``--workers`` threads; a connection beyond them is
answered ``503`` at once. A client must send its request within ``--timeout`` seconds (and each
read or write must progress within it), so half-sent requests cannot hold workers; a client
that goes away mid-download costs one log line, not a traceback.
"""

import argparse
import http.server
import mimetypes
import os
import sys
import threading
import time
import urllib.parse
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..errors import RafError
from .. import argtypes

#: The built viewer: inside an installed package (``pip install`` copies Web/dist to raf/web,
#: see Python/setup.py), else Web/dist of the source checkout this file is in.
_INSTALLED_WEB_ROOT = Path(__file__).resolve().parents[1] / "web"
DEFAULT_WEB_ROOT = (_INSTALLED_WEB_ROOT if (_INSTALLED_WEB_ROOT / "index.html").is_file()
                    else Path(__file__).resolve().parents[3] / "Web" / "dist")
STORE_PREFIX = "/store/"

_TYPES = {".js": "text/javascript", ".mjs": "text/javascript", ".css": "text/css",
          ".html": "text/html", ".json": "application/json", ".csv": "text/csv",
          ".png": "image/png", ".f32": "application/octet-stream"}


def _resolve(root, rel):
    """``root / rel`` for a URL path ``rel``, or None if it would leave ``root``."""
    parts = [p for p in rel.split("/") if p and p != "."]
    if any(p == ".." or os.sep in p or (os.altsep and os.altsep in p) for p in parts):
        return None
    path = Path(root, *parts)
    try:
        path.resolve().relative_to(Path(root).resolve())
    except ValueError:  # a symbolic link out of the folder
        return None
    return path


class _DeadlineReader:
    """``rfile`` with a deadline for the whole request head: a client that sends its request
    a byte at a time still runs out of time."""

    def __init__(self, raw, deadline):
        self._raw, self._deadline = raw, deadline

    def readline(self, *args):
        if time.monotonic() > self._deadline:
            raise TimeoutError("the request took longer than the request timeout")
        return self._raw.readline(*args)

    def __getattr__(self, name):
        return getattr(self._raw, name)


class Handler(http.server.SimpleHTTPRequestHandler):
    """Files of the viewer at ``/``, files of the store at ``/store/``."""

    web_root = None
    store_root = None
    verbose = False
    #: Seconds each socket operation may wait, and the whole request head may take.
    timeout = 15.0

    def setup(self):
        super().setup()
        self.rfile = _DeadlineReader(self.rfile, time.monotonic() + self.timeout)

    def translate_path(self, path):
        path = urllib.parse.unquote(urllib.parse.urlsplit(path).path)
        if path == "/store":
            path = STORE_PREFIX
        if path.startswith(STORE_PREFIX):
            target = _resolve(self.store_root, path[len(STORE_PREFIX):])
        else:
            target = _resolve(self.web_root, path)
            if target is not None and target.is_dir():
                target = target / "index.html"
        return str(target) if target is not None else ""

    def send_head(self):
        path = self.translate_path(self.path)
        if not path or not os.path.isfile(path):
            self.send_error(404, "File not found")
            return None
        return super().send_head()

    def list_directory(self, path):  # never list folders
        self.send_error(404, "File not found")
        return None

    def guess_type(self, path):
        return _TYPES.get(os.path.splitext(path)[1].lower()) or mimetypes.guess_type(path)[0] \
            or "application/octet-stream"

    def end_headers(self):
        self.send_header("Cache-Control", "no-cache")
        self.send_header("X-Content-Type-Options", "nosniff")
        super().end_headers()

    def log_message(self, fmt, *args):
        if self.verbose:
            super().log_message(fmt, *args)


class Server(http.server.HTTPServer):
    """An HTTP server with a bounded pool of worker threads: a connection that finds every
    worker busy is answered 503 and closed, so no number of clients can make it start threads
    without bound."""

    allow_reuse_address = True

    def __init__(self, address, handler, workers=16):
        self.workers = workers
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="raf-serve")
        self._slots = threading.BoundedSemaphore(workers)
        super().__init__(address, handler)  # binds; closes the server (and pool) on failure

    def process_request(self, request, client_address):
        if not self._slots.acquire(blocking=False):
            try:
                request.sendall(b"HTTP/1.0 503 Service Unavailable\r\nContent-Length: 0\r\n"
                                b"Retry-After: 1\r\nConnection: close\r\n\r\n")
            except OSError:
                pass
            self.shutdown_request(request)
            return
        try:
            self._pool.submit(self._serve, request, client_address)
        except RuntimeError:  # the pool is shut down: the server is closing
            self._slots.release()
            self.shutdown_request(request)

    def _serve(self, request, client_address):
        try:
            self.finish_request(request, client_address)
        except BaseException:  # noqa: BLE001 - reported in one line by handle_error
            self.handle_error(request, client_address)
        finally:
            self.shutdown_request(request)
            self._slots.release()

    def handle_error(self, request, client_address):
        """One line, no traceback: clients that go away or time out are routine."""
        exc = sys.exc_info()[1]
        if isinstance(exc, (ConnectionError, TimeoutError, OSError)):
            what = "client went away or timed out (%s)" % (type(exc).__name__)
        else:
            what = "error: %s: %s" % (type(exc).__name__, exc)
        print("raf serve: %s:%s: %s" % (client_address[0], client_address[1], what),
              file=sys.stderr, flush=True)

    def server_close(self):
        super().server_close()
        self._pool.shutdown(wait=False, cancel_futures=True)


def make_server(store, host="127.0.0.1", port=8000, web_root=None, verbose=False,
                workers=16, timeout=15.0):
    """A server for ``store`` (not yet started); raises RafError naming what is wrong."""
    store = Path(store)
    if store.name in ("raf.json", "data.csv") and store.is_file():
        store = store.parent
    if not store.is_dir():
        raise RafError("%s: not a directory (give the store's folder)" % store)
    web = Path(web_root) if web_root is not None else DEFAULT_WEB_ROOT
    if not (web / "index.html").is_file():
        raise RafError("%s: the viewer is not built there (no index.html); build it with "
                       "'npm ci && npm run build' in Web/, or give --web-root" % web)
    if not (isinstance(workers, int) and workers >= 1):
        raise RafError("--workers must be an integer >= 1, got %r" % (workers,))
    if not (timeout > 0):
        raise RafError("--timeout must be a number of seconds > 0, got %r" % (timeout,))
    handler = type("RafHandler", (Handler,), {"web_root": str(web), "store_root": str(store),
                                              "verbose": verbose, "timeout": float(timeout)})
    try:
        return Server((host, port), handler, workers=workers)
    except OSError as exc:
        raise RafError("cannot listen on %s:%d (%s); choose another --port (0: any free one)"
                       % (host, port, exc.strerror or exc)) from None


def run(args):
    server = make_server(args.store, args.host, args.port, args.web_root, args.verbose,
                         args.workers, args.timeout)
    host, port = server.server_address[:2]
    shown = "localhost" if host in ("127.0.0.1", "::1") else host
    if not (Path(args.store) / "raf.json").is_file() and Path(args.store).name != "raf.json":
        print("note: %s has no raf.json yet; the page will say so until it appears" % args.store,
              file=sys.stderr)
    print("RAF viewer for %s: http://%s:%d/  (Ctrl+C stops)" % (args.store, shown, port),
          flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


def _positive_int(text):
    value = argtypes.nonnegative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("%r must be >= 1" % text)
    return value


def register(subparsers):
    """Add the ``serve`` sub-command."""

    p = subparsers.add_parser("serve", help="serve the web viewer and a store on localhost",
                              description=__doc__.split("\n\n", 1)[1].strip())
    p.add_argument("store", metavar="STORE", help="store directory (or its raf.json)")
    p.add_argument("--port", type=argtypes.nonnegative_int, default=8000, metavar="P",
                   help="TCP port (default 8000; 0 picks a free one)")
    p.add_argument("--host", default="127.0.0.1", metavar="ADDR",
                   help="address to listen on (default 127.0.0.1, this computer only; "
                        "0.0.0.0 makes the store visible to the whole network)")
    p.add_argument("--web-root", metavar="DIR",
                   help="the built viewer to serve (default: Web/dist of this checkout)")
    p.add_argument("--verbose", action="store_true", help="log every request on stderr")
    p.add_argument("--workers", type=_positive_int, default=16, metavar="N",
                   help="connections served at once (default 16); more are answered 503")
    p.add_argument("--timeout", type=argtypes.positive, default=15.0, metavar="S",
                   help="seconds a client has to send its request, and each read or write "
                        "to progress (default 15)")
    p.set_defaults(run=run)
