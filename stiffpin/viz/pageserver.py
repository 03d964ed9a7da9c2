"""The control panel page's HTTP server: a thread of this process, standard library only.

``GET /`` is the page (:func:`stiffpin.viz.panel.page`, with a Content-Security-Policy that lets
it load nothing from elsewhere), ``GET /state?since=N`` a long poll for changes made from Python,
``POST /set`` a control change (JSON, answered by the handle's ``apply``). Every request is first
checked: its ``Host`` must name this server and its ``Origin``, when sent, be this server's page
(:func:`stiffpin.viz.hosts.request_refusal`), else 403 (DNS rebinding). The handle it serves is an
:class:`~stiffpin.viz.interactive.InteractiveViewer` (``state``, ``url``, ``panel_spec``,
``wait_for_change``, ``apply``).
"""

from __future__ import annotations

import json
import socket
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlsplit

from stiffpin.exceptions import RequestError, ViewerError
from stiffpin.viz.hosts import request_refusal, split_host
from stiffpin.viz.panel import page

#: [bytes] the largest request body the server reads.
MAX_BODY = 64 * 1024


def checked_port(port) -> int | None:
    """``port`` as an int in 1..65535, or None (a free one).

    Raises
    ------
    ViewerError: any other value.
    """
    if port is None:
        return None
    if isinstance(port, bool) or not isinstance(port, int | float) or int(port) != port or not 1 <= int(port) <= 65535:
        raise ViewerError(f"--page-port {port!r}: a TCP port is a whole number from 1 to 65535")
    return int(port)


class PageServer:
    """The page's HTTP server, in a thread: ``GET /`` the page, ``GET /state?since=N`` the state
    once newer than version N (long poll), ``POST /set`` a control change (JSON).

    Parameters
    ----------
    handle: the :class:`~stiffpin.viz.interactive.InteractiveViewer` it serves.
    host: the address to listen on; port: its port, 1 to 65535 (None: a free one).

    Raises
    ------
    ViewerError: when it cannot listen there.
    """

    def __init__(self, handle, host: str, port: int | None):
        address = host.strip("[]")
        port = checked_port(port)
        names = set()
        if address in ("0.0.0.0", "::"):
            names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
        connections: set = set()

        class Server(ThreadingHTTPServer):
            address_family = socket.AF_INET6 if ":" in address else socket.AF_INET
            daemon_threads = True

            def get_request(self):
                conn, peer = super().get_request()
                connections.add(conn)
                return conn, peer

            def shutdown_request(self, request):
                connections.discard(request)
                super().shutdown_request(request)

            def handle_error(self, request, client_address):
                # A page closed or the server stopping mid-answer: nothing for the user to see.
                if not isinstance(sys.exc_info()[1], OSError):
                    print(f"stiffpin viewer: a request failed: {sys.exc_info()[1]!r}", file=sys.stderr)

        try:
            self.httpd = Server((address, int(port or 0)), _handler(handle, address, frozenset(names)))
        except OSError as exc:
            raise ViewerError(f"the control panel cannot listen on {host} port {port or 'any'}: {exc.strerror or exc}") from None
        self.port = int(self.httpd.server_address[1])
        self.url = f"http://{'[' + address + ']' if ':' in address else address}:{self.port}/"
        self._connections = connections
        self.running = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.1}, name="stiffpin-panel", daemon=True)
        self.thread.start()

    def stop(self) -> None:
        """Stop serving, close every open connection and the socket (idempotent)."""
        if not self.running:
            return
        self.running = False
        self.httpd.shutdown()
        for conn in list(self._connections):
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        self.httpd.server_close()
        self.thread.join(5)


def _handler(handle, address: str, names: frozenset):
    """The request handler class of a :class:`PageServer` (checks Host and Origin first)."""

    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"
        disable_nagle_algorithm = True  # small answers go out at once (no 40 ms delayed-ACK wait)
        timeout = 60
        server_version = "stiffpin"

        def log_message(self, format, *args):  # noqa: A002 (the standard library's name)
            pass

        def _send(self, status: int, body: bytes, content_type: str, extra: dict | None = None) -> None:
            self.send_response(status)
            self.send_header("Content-Type", content_type)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            for k, v in (extra or {}).items():
                self.send_header(k, v)
            self.end_headers()
            connection = self.wfile  # the client's socket, not a file
            connection.write(body)

        def _json(self, status: int, payload: dict) -> None:
            self._send(status, json.dumps(payload, allow_nan=False).encode(), "application/json")

        def _text(self, status: int, text: str) -> None:
            self._send(status, (text + "\n").encode(), "text/plain; charset=utf-8")

        def _refused(self) -> bool:
            why = request_refusal(self.headers.get("Host"), self.headers.get("Origin"), address, self.server.server_address[1], names)
            if why:
                self._text(403, f"stiffpin viewer: refused, {why}")
            return why is not None

        def do_GET(self):  # noqa: N802 (http.server's name)
            if self._refused():
                return
            url = urlsplit(self.path)
            if handle.state is None:
                self._text(503, "stiffpin viewer: nothing shown yet")
            elif url.path == "/":
                meshcat = urlsplit(handle.url)
                name, _ = split_host(self.headers["Host"])
                name = f"[{name}]" if ":" in name else name
                origin = f"http://{name}:{meshcat.port}"
                csp = (f"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; "
                       f"frame-src {origin}; base-uri 'none'; form-action 'none'")
                self._send(200, page(handle.panel_spec(f"{origin}{meshcat.path}")).encode(), "text/html; charset=utf-8",
                           {"Content-Security-Policy": csp, "X-Content-Type-Options": "nosniff"})
            elif url.path == "/state":
                try:
                    since = int(parse_qs(url.query).get("since", ["-1"])[0])
                except ValueError:
                    self._text(400, "stiffpin viewer: since= takes a version number")
                    return
                self._json(200, handle.wait_for_change(since))
            else:
                self._text(404, "stiffpin viewer: no such page")

        def do_POST(self):  # noqa: N802
            if self._refused():
                return
            if urlsplit(self.path).path != "/set":
                self._text(404, "stiffpin viewer: no such page")
                return
            try:
                length = int(self.headers.get("Content-Length") or 0)
            except ValueError:
                length = -1
            if not 0 < length <= MAX_BODY:
                self._text(413 if length > MAX_BODY else 400, f"stiffpin viewer: a request body of 1 to {MAX_BODY} bytes, "
                                                              "its Content-Length a whole number")
                self.close_connection = True
                return
            try:
                request = json.loads(self.rfile.read(length))
            except (ValueError, UnicodeDecodeError, RecursionError):  # RecursionError: arrays nested thousands deep
                self._text(400, "stiffpin viewer: the body is not JSON (or is nested too deep)")
                return
            if not isinstance(request, dict) or handle.state is None:
                self._text(400, "stiffpin viewer: send a JSON object of control values")
                return
            try:
                answer = handle.apply(request)
            except RequestError as exc:
                self._text(400, f"stiffpin viewer: {exc}")
                return
            except Exception as exc:  # a bug, not the user's input: say it in one line, keep serving
                self._text(500, f"stiffpin viewer: {type(exc).__name__}: {exc}")
                return
            self._json(200, answer)

    return Handler

