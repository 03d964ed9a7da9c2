"""Meshcat commands sent back to back: one burst per update instead of one round trip per command.

meshcat's ``ViewerWindow.send`` writes a command on a REQ socket and waits for the server's
``ok`` before the next one, so an update of the Gough platform (16 transforms) is 16 round trips
between two processes, each a wait for the other to be scheduled. Inside :func:`burst` the
window's socket is a :class:`PipelinedSocket`: each command goes out at once on a DEALER socket
connected to the same REP server (which answers them in order), and the replies are read and
checked when the burst ends. The server sees the same commands in the same order; its websocket
clients get them together, and draw them in one frame.
"""

from __future__ import annotations

from contextlib import contextmanager

from stiffpin.exceptions import ViewerError


class PipelinedSocket:
    """Stands in for a ``ViewerWindow``'s REQ socket during a burst.

    ``send_multipart`` sends at once on a DEALER socket (with the empty delimiter frame a REP
    server expects), ``recv`` answers ``ok`` at once; :meth:`flush` reads the server's replies.

    Parameters
    ----------
    zmq_url: the Meshcat server's command socket.
    timeout: [s] for the server to take or answer a command.
    """

    def __init__(self, zmq_url: str, timeout: float):
        import zmq

        self.socket = zmq.Context.instance().socket(zmq.DEALER)
        self.socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
        self.socket.setsockopt(zmq.SNDTIMEO, int(timeout * 1000))
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(zmq_url)
        self.zmq_url = zmq_url
        self.timeout = timeout
        self.pending = 0

    def send_multipart(self, frames) -> None:
        import zmq

        try:
            self.socket.send_multipart([b"", *frames])
        except zmq.Again:
            raise ViewerError(f"the Meshcat server at {self.zmq_url} did not take a command within {self.timeout:g} s") from None
        self.pending += 1

    def recv(self) -> bytes:
        return b"ok"  # the real reply is read by flush()

    def flush(self) -> None:
        """Read every outstanding reply; each must be ``ok``."""
        import zmq

        while self.pending:
            try:
                reply = self.socket.recv_multipart()
            except zmq.Again:
                raise ViewerError(f"the Meshcat server at {self.zmq_url} did not answer within {self.timeout:g} s") from None
            self.pending -= 1
            if reply[-1] != b"ok":
                raise ViewerError(f"the Meshcat server refused a command: {reply[-1].decode('utf-8', 'replace')}")

    def close(self) -> None:
        self.socket.close(linger=0)


@contextmanager
def burst(window, pipe: PipelinedSocket):
    """Within the block, ``window.send`` (a ``meshcat`` ``ViewerWindow``) goes through ``pipe``;
    at its end every reply has been read. Only ``send`` may be used inside (not ``get_scene``).
    """
    real = window.zmq_socket
    window.zmq_socket = pipe
    try:
        yield
    finally:
        window.zmq_socket = real
        pipe.flush()
