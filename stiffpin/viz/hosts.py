"""Whether an HTTP request names the server it reached: the Host and Origin checks (DNS rebinding).

A page from another site whose name was rebound to this machine's address reaches a loopback
server with that site's name in its ``Host`` header (and its own ``Origin``). A server that
answers only requests naming its own address (an IP literal with the served port, ``localhost``
on a loopback server, or a name it was told to serve under) gives such a page nothing. Pure
standard library, no server: both the control panel's server (:mod:`stiffpin.viz.interactive`)
and the Meshcat server (:mod:`stiffpin.viz.server`) can call :func:`request_allowed`.
"""

from __future__ import annotations

import ipaddress


def is_loopback(address: str) -> bool:
    """Whether the listening address is this machine's loopback (127.0.0.0/8, ::1, localhost)."""
    address = address.strip().strip("[]").lower()
    if address == "localhost":
        return True
    try:
        return ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def split_host(value: str) -> tuple[str, str]:
    """``host[:port]`` (``[v6]:port`` for IPv6) as (host in lower case, port text or ``""``)."""
    value = value.strip().lower()
    if value.startswith("["):
        host, _, rest = value[1:].partition("]")
        return host, rest[1:] if rest.startswith(":") else rest
    if value.count(":") == 1:
        host, _, port = value.partition(":")
        return host, port
    return value, ""


def allowed_host(value: str | None, web_host: str, port: int, names=frozenset()) -> bool:
    """Whether a ``Host`` header (or an ``Origin``'s ``host[:port]``) names this server.

    Parameters
    ----------
    value: ``host[:port]`` as the request gives it; None or empty is refused.
    web_host: the address the server listens on (``127.0.0.1``, ``0.0.0.0``, a name, ...).
    port: the port it listens on; the value must carry it (or none, for port 80).
    names: further host names to accept (e.g. this machine's name on a wildcard address).

    An IP literal is accepted with the right port (rebinding needs a name); a name only when it
    is ``localhost`` on a loopback server, ``web_host`` itself, or one of ``names``.
    """
    if not value:
        return False
    host, given_port = split_host(value)
    expected = str(int(port))
    if given_port != expected and not (given_port == "" and expected == "80"):
        return False
    try:
        ipaddress.ip_address(host)
        return True
    except ValueError:
        pass
    accepted = {web_host.strip().strip("[]").lower(), *(n.lower() for n in names)}
    return (host == "localhost" and is_loopback(web_host)) or host in accepted


def origin_authority(origin: str) -> str | None:
    """The ``host[:port]`` of an ``Origin`` header of an http(s) page; None for ``null`` or another scheme."""
    scheme, sep, rest = origin.strip().partition("://")
    if not sep or scheme.lower() not in ("http", "https"):
        return None
    return rest.split("/", 1)[0]


def same_origin(origin: str, host: str) -> bool:
    """Whether ``Origin`` is the origin of a page this server sent under the ``Host`` it was reached
    by: ``http://`` and the same host and port (port 80 may be left out). The servers speak http
    only, so an ``https://`` origin is another site's page.
    """
    scheme, sep, _ = origin.strip().partition("://")
    authority = origin_authority(origin)
    if not sep or scheme.lower() != "http" or authority is None:
        return False

    def canonical(value):
        name, port = split_host(value)
        return name, port or "80"

    return canonical(authority) == canonical(host)


def request_refusal(host: str | None, origin: str | None, web_host: str, port: int, names=frozenset()) -> str | None:
    """Why a request must be refused, or None when it names this server.

    Parameters
    ----------
    host: the request's ``Host`` header (required).
    origin: its ``Origin`` header, or None when the client sent none (a navigation, a script
        outside a browser). When sent it must be this very page's origin (:func:`same_origin`):
        another page of this machine, reached by an IP literal (``http://127.0.0.2:PORT``), is
        another site and may neither write nor open a websocket (issue 27).
    web_host, port, names: as for :func:`allowed_host`.
    """
    if not allowed_host(host, web_host, port, names):
        return f"the Host header {host!r} does not name this server ({web_host} port {port})"
    if origin is not None and not same_origin(origin, host):
        return f"the Origin {origin!r} is not this server's page (http://{host})"
    return None


def request_allowed(host: str | None, origin: str | None, web_host: str, port: int, names=frozenset()) -> bool:
    """Whether a request with these ``Host`` and ``Origin`` headers may be answered (:func:`request_refusal`)."""
    return request_refusal(host, origin, web_host, port, names) is None
