"""The Meshcat server's lifecycle: a child process serving the page, started, read and stopped.

The web server listens on 127.0.0.1 unless ``host`` says otherwise; its ZeroMQ command socket is
always on 127.0.0.1. The process stops with :meth:`Server.stop`, at the interpreter's exit, and
by itself when its parent dies. Also here: importing meshcat quietly (:func:`import_meshcat`) and
the error of a viewer that cannot start or reach its server
(:class:`~stiffpin.exceptions.ViewerError`).

The address is checked before the server starts (:func:`check_address`): a host name that
resolves (within :data:`RESOLVE_TIMEOUT`), a port in 1..65535. Every request the server answers
must name it: its ``Host`` header must be the served address (an IP literal, ``localhost`` on
loopback, the ``--host`` name, or this machine's name on a wildcard address) with its port, and
an ``Origin``, when sent, the same. Otherwise it gets 403: a page from another site whose name
was rebound to this machine (DNS rebinding) cannot load the scene or open its websocket
(:func:`stiffpin.viz.hosts.request_allowed`).
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
import tempfile

from stiffpin.exceptions import ViewerError
from stiffpin.viz.hosts import request_allowed

SERVER_TIMEOUT = 30.0  # [s] for the server to start and to answer a command
RESOLVE_TIMEOUT = 5.0  # [s] for the host name to resolve


def import_meshcat():
    """Import meshcat, whose 0.3.2 server module imports pyzmq's deprecated ``zmq.eventloop.ioloop``."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, module="zmq")
        warnings.filterwarnings("ignore", message=".*zmq.eventloop.ioloop is deprecated.*")
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.servers.zmqserver
    return meshcat


def check_address(host: str, port: int | None) -> tuple[str, int | None]:
    """The web server's address, checked: a host that resolves, a port in 1..65535 (or None).

    Raises
    ------
    ViewerError: an empty host, a host that does not resolve within :data:`RESOLVE_TIMEOUT`, a
        port out of range.
    """
    import socket
    import threading

    host = str(host).strip()
    if not host:
        raise ViewerError('--host "": give an address to listen on (127.0.0.1 for this machine only, 0.0.0.0 for every interface)')
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if port is not None:
        if isinstance(port, bool) or int(port) != port or not 1 <= int(port) <= 65535:
            raise ViewerError(f"--port {port!r}: a TCP port is a whole number from 1 to 65535")
        port = int(port)
    answer: list = []

    def resolve():
        try:
            answer.append(socket.getaddrinfo(host, None, type=socket.SOCK_STREAM))
        except (OSError, UnicodeError) as exc:
            answer.append(exc)

    worker = threading.Thread(target=resolve, daemon=True, name="stiffpin-resolve")
    worker.start()
    worker.join(RESOLVE_TIMEOUT)
    if not answer:
        raise ViewerError(f"--host {host}: the name did not resolve within {RESOLVE_TIMEOUT:g} s; give an IP address")
    if isinstance(answer[0], BaseException):
        raise ViewerError(f"--host {host}: cannot resolve the name ({answer[0]}); give an IP address such as 127.0.0.1")
    return host, port


def serve(web_host: str, port: str, parent_pid: str) -> None:
    """Run a Meshcat server (in a child process): web on ``web_host``, ZeroMQ on 127.0.0.1.

    meshcat 0.3.2's bridge listens on every interface; this one passes the address to tornado.
    Prints ``zmq_url=`` and ``web_url=`` lines, then stops when its parent dies or on SIGTERM.

    Parameters
    ----------
    web_host: the address the web server listens on.
    port: the web server's port, or ``""`` for the first free one from 7000.
    parent_pid: the process id whose end stops the server.
    """
    import signal
    import socket

    import tornado.ioloop
    import tornado.web

    zmqserver = import_meshcat().servers.zmqserver
    names = {web_host.lower()}
    if web_host in ("0.0.0.0", "::"):
        names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
    names = frozenset(names)

    class Forbidden(tornado.web.RequestHandler):
        def prepare(self):
            self.set_status(403)
            self.finish("stiffpin viewer: this request does not name the server's address (Host or Origin)\n")

    class GuardedApplication(tornado.web.Application):
        """meshcat's application, refusing requests whose Host or Origin is not this server."""

        served_port = 0

        def find_handler(self, request, **kwargs):
            if not request_allowed(request.headers.get("Host"), request.headers.get("Origin"), web_host, self.served_port, names):
                return self.get_handler_delegate(request, Forbidden)
            return super().find_handler(request, **kwargs)

    class LocalBridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self):
            meshcat_app = super().make_app()
            app = GuardedApplication(meshcat_app.wildcard_router.rules, **meshcat_app.settings)

            def listen_on_host(port, **kwargs):
                server = tornado.web.Application.listen(app, port, address=web_host, **kwargs)
                app.served_port = int(port)
                return server

            app.listen = listen_on_host
            return app

    bridge = LocalBridge(host="127.0.0.1", port=int(port) if port else None)
    bridge.web_url = f"http://{web_host if ':' not in web_host else '[' + web_host + ']'}:{bridge.fileserver_port}/static/"
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    loop = tornado.ioloop.IOLoop.current()
    parent = int(parent_pid)

    def check_parent():
        if os.getppid() != parent:
            loop.stop()

    tornado.ioloop.PeriodicCallback(check_parent, 500).start()
    signal.signal(signal.SIGTERM, lambda *_: loop.add_callback_from_signal(loop.stop))
    signal.signal(signal.SIGINT, lambda *_: loop.add_callback_from_signal(loop.stop))
    loop.start()


class Server:
    """A Meshcat server in a child process (see :func:`serve`).

    Parameters
    ----------
    host: the address the web server listens on (default 127.0.0.1: this machine only).
    port: the web server's port (default: the first free one from 7000).

    Attributes
    ----------
    process: the ``subprocess.Popen`` of the server.
    zmq_url: its command socket (always on 127.0.0.1).
    web_url: the page to open.

    Raises
    ------
    ViewerError: when the address is refused (:func:`check_address`) or the server does not
        start (e.g. the port is busy).
    """

    def __init__(self, host: str = "127.0.0.1", port: int | None = None):
        host, port = check_address(host, port)
        self._stderr = tempfile.TemporaryFile()
        code = "import sys; from stiffpin.viz.server import serve; serve(*sys.argv[1:])"
        args = [sys.executable, "-c", code, host, "" if port is None else str(int(port)), str(os.getpid())]
        # A session of its own: a Ctrl-C in the terminal reaches the caller, which stops it.
        self.process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self._stderr, stdin=subprocess.DEVNULL, start_new_session=True)
        atexit.register(self.stop)
        try:
            self.zmq_url = self._read_line("zmq_url=")
            self.web_url = self._read_line("web_url=")
        except BaseException:
            self.stop()
            raise
        self.process.stdout.close()

    def _read_line(self, prefix: str) -> str:
        line = self.process.stdout.readline().decode("utf-8", "replace").strip()
        if not line.startswith(prefix):
            self.process.wait(timeout=SERVER_TIMEOUT)
            self._stderr.seek(0)
            lines = [x for x in self._stderr.read().decode("utf-8", "replace").strip().splitlines() if x.strip()]
            why = lines[-1] if lines else f"exit status {self.process.returncode}"
            raise ViewerError(f"the Meshcat server did not start: {why}")
        return line[len(prefix) :]

    def connect(self):
        """A ``meshcat.Visualizer`` that sends its commands to this server.

        Its ZeroMQ socket gives up after ``SERVER_TIMEOUT`` (``zmq.Again``) and does not linger.
        """
        import zmq

        meshcat = import_meshcat()
        # meshcat's ViewerWindow() prints the URL and leaks a socket: set one up by hand.
        window = meshcat.visualizer.ViewerWindow.__new__(meshcat.visualizer.ViewerWindow)
        window.zmq_url, window.web_url, window.server_proc = self.zmq_url, self.web_url, self.process
        window.connect_zmq()
        sock = window.zmq_socket
        sock.setsockopt(zmq.RCVTIMEO, int(SERVER_TIMEOUT * 1000))
        sock.setsockopt(zmq.SNDTIMEO, int(SERVER_TIMEOUT * 1000))
        sock.setsockopt(zmq.LINGER, 0)
        return meshcat.Visualizer(window=window)

    @property
    def running(self) -> bool:
        """Whether the server process is still alive."""
        return self.process.poll() is None

    def stop(self) -> None:
        """Stop the server process and wait for it (idempotent)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout and not self.process.stdout.closed:
            self.process.stdout.close()
        self._stderr.close()
        atexit.unregister(self.stop)
