"""Ray cluster addresses, checked without Ray: the forms ``rnnik.distributed.connect`` takes.

Kept apart from ``rnnik.distributed`` so that the command line and the reach job can reject a
malformed address at once, without importing Ray (which ``import rnnik`` never does).
"""

from __future__ import annotations

import ipaddress
import re
from dataclasses import dataclass
from typing import Optional

from rnnik._rnnik import SettingsError

__all__ = ["Address", "parse_address", "ADDRESS_FORMS"]

ADDRESS_FORMS = "'auto', 'host:port' (a cluster's GCS, e.g. host:6379) or 'ray://host:port' (Ray's client, e.g. ray://host:10001)"
"""The address forms, as error messages name them."""

_FORM = re.compile(r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[^\]]*\]|[^:/\[\]]*):(?P<port>[^:/]*)$")
_LABEL = re.compile(r"^(?!-)[A-Za-z0-9-]{1,63}(?<!-)$")


@dataclass(frozen=True)
class Address:
    """A checked address: ``text`` as given; ``host`` and ``port`` (None for ``"auto"``, which
    Ray resolves itself); ``client`` for ``ray://`` (Ray's client, over gRPC)."""

    text: str
    host: Optional[str]
    port: Optional[int]
    client: bool


def _valid_host(host: str) -> bool:
    if host.startswith("[") and host.endswith("]"):
        try:
            return ipaddress.ip_address(host[1:-1]).version == 6
        except ValueError:
            return False
    labels = host.rstrip(".").split(".")
    if all(label.isdigit() for label in labels):
        # All digits reads as an IPv4 address, so it must be a valid one (not 999.1.1.1).
        try:
            ipaddress.IPv4Address(host)
        except ValueError:
            return False
        return True
    return bool(host) and len(host) <= 253 and all(_LABEL.match(label) for label in labels)


def parse_address(address: object) -> Address:
    """Checks the form of a Ray cluster address (it does not look the host up or connect).

    Args:
        address: ``"auto"``, ``"host:port"`` or ``"ray://host:port"``.

    Raises:
        SettingsError: not a string of one of those forms, naming what is wrong.
    """
    if not isinstance(address, str):
        raise SettingsError(f"a Ray address must be a string, {ADDRESS_FORMS}; got {address!r}")
    if address == "auto":
        return Address(address, None, None, client=False)
    match = _FORM.match(address)
    if match is None:
        raise SettingsError(f"Ray address {address!r} is not {ADDRESS_FORMS}")
    scheme, host, port_text = match.group("scheme"), match.group("host"), match.group("port")
    if scheme is not None and scheme != "ray":
        raise SettingsError(f"Ray address {address!r}: the scheme must be ray:// (Ray's client), got {scheme}://")
    if not _valid_host(host):
        raise SettingsError(f"Ray address {address!r}: {host!r} is not a host name or an IP address")
    if not (port_text.isdigit() and 1 <= int(port_text) <= 65535):
        raise SettingsError(f"Ray address {address!r}: the port must be a number from 1 to 65535, got {port_text!r}")
    bare = host[1:-1] if host.startswith("[") else host
    return Address(address, bare, int(port_text), client=scheme == "ray")
