"""The LCM URL: on the host unless asked (a multicast TTL of 0)."""
from __future__ import annotations

from urllib.parse import parse_qs, urlparse

from ..config import ConfigError

DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"
SCHEMES = ("udpm", "memq")


def url_ttl(url: str) -> int:
    """The multicast TTL of an LCM URL (LCM's default, 0, when not given);
    ConfigError (--lcm) if it is not an LCM URL bh_drake speaks."""
    parsed = urlparse(url)
    if parsed.scheme not in SCHEMES:
        raise ConfigError("--lcm", url, f"an LCM URL udpm://GROUP:PORT?ttl=0 (schemes: "
                          f"{', '.join(SCHEMES)})")
    if parsed.scheme == "memq":
        return 0
    if not parsed.hostname or parsed.port is None:
        raise ConfigError("--lcm", url, "udpm://GROUP:PORT?ttl=0, e.g. " + DEFAULT_URL)
    ttl = parse_qs(parsed.query).get("ttl", ["0"])[-1]
    try:
        return int(ttl)
    except ValueError:
        raise ConfigError("--lcm", url, "a ttl that is an integer >= 0") from None


def check_url(url: str, allow_network: bool) -> None:
    """ConfigError (--lcm) if ``url`` would send beyond the host (ttl > 0)
    without ``allow_network``."""
    ttl = url_ttl(url)
    if ttl < 0:
        raise ConfigError("--lcm", url, "a ttl that is an integer >= 0")
    if ttl > 0 and not allow_network:
        raise ConfigError("--lcm", url, "ttl=0 (on this host only); a ttl > 0 sends beyond "
                          "the host and needs --allow-network")
