"""The collect stage's configuration: where sessions go, which DeFINE settings run, how the server listens."""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass, field
from pathlib import Path

from stages.collect.errors import CollectConfigError

__all__ = ["DEFAULT_PORT", "DEFAULT_SETTINGS", "CollectConfig"]

#: DeFINE's own ``StreamingAssets`` (MIT), shipped with the package.
DEFAULT_SETTINGS = Path(__file__).resolve().parent / "define_assets"
DEFAULT_PORT = 8765
MIN_TOKEN = 16


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class CollectConfig:
    """What ``miracle collect`` serves and writes.

    Sessions go to ``out/<scenario>_<locomotion>/<ppid>/S<nnn>/`` in DeFINE's format. The settings are
    DeFINE's ``StreamingAssets`` files: ``Scenario/<scenario>.json``, ``Environment/<environment>.json``,
    ``Locomotion/<locomotion>.json``, ``Scoring/<scoring>.json`` under ``settings``. ``trials_per_block``
    overrides the scenario's trial counts (both blocks). Serving beyond the loopback needs ``token``.
    """

    out: Path = field(
        default=Path("out/collected"),
        metadata={"help": "study folder for the DeFINE session folders", "metavar": "RAW"},
    )
    host: str = field(
        default="127.0.0.1", metadata={"help": "address to listen on (beyond loopback: --token)"}
    )
    port: int | None = field(
        default=None,
        metadata={"help": f"port to listen on (default: {DEFAULT_PORT}; 0 and --bots: any free)"},
    )
    token: str | None = field(
        default=None, metadata={"help": "access token (at least 16 characters) required to serve a network"}
    )
    scenario: str = field(default="scenario1", metadata={"help": "DeFINE scenario (Scenario/<name>.json)"})
    locomotion: str = field(
        default="keyboard", metadata={"help": "DeFINE locomotion (a browser drives keyboard only)"}
    )
    environment: str = field(
        default="default", metadata={"help": "DeFINE environment (Environment/<name>.json)"}
    )
    scoring: str = field(default="Method 1", metadata={"help": "DeFINE scoring method (Scoring/<name>.json)"})
    settings: Path | None = field(
        default=None,
        metadata={
            "help": "a DeFINE StreamingAssets folder (default: DeFINE's own, shipped)",
            "metavar": "DIR",
        },
    )
    trials_per_block: int | None = field(
        default=None, metadata={"help": "trials in each block instead of the scenario's", "metavar": "K"}
    )
    consent: Path | None = field(
        default=None,
        metadata={"help": "your information and consent text (plain text, blank lines between paragraphs)"},
    )
    simulated: bool = False  # set by `miracle collect --bots`: every session is a bot's, and says so
    seed: int | None = field(
        default=None, metadata={"help": "seed for starts, active goals and bots (default: fresh entropy)"}
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "out", Path(self.out))
        if self.port is None:
            object.__setattr__(self, "port", DEFAULT_PORT)
        object.__setattr__(
            self, "settings", DEFAULT_SETTINGS if self.settings is None else Path(self.settings)
        )
        if self.port is None or not 0 <= self.port <= 65535:
            msg = f"--port {self.port}: must be between 0 and 65535"
            raise CollectConfigError(msg)
        if self.token is not None and (len(self.token) < MIN_TOKEN or not self.token.isprintable()):
            msg = f"--token: must be at least {MIN_TOKEN} printable characters"
            raise CollectConfigError(msg)
        if not _is_loopback(self.host) and self.token is None:
            msg = f"--host {self.host}: serving beyond this machine needs --token ({MIN_TOKEN}+ characters)"
            raise CollectConfigError(msg)
        if self.trials_per_block is not None and not 1 <= self.trials_per_block <= 1000:
            msg = f"--trials-per-block {self.trials_per_block}: must be between 1 and 1000"
            raise CollectConfigError(msg)
        if self.seed is not None and self.seed < 0:
            msg = f"--seed {self.seed}: must be a non-negative integer"
            raise CollectConfigError(msg)

    @property
    def loopback(self) -> bool:
        """True when the server is reachable from this machine only."""
        return _is_loopback(self.host)
