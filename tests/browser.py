"""The system Chromium the browser tests drive (Debian package chromium, installed by
.ci/run), with the flags that keep it off the network and quiet on this machine."""

from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
