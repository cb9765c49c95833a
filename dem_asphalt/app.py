"""The explorers as a Voilà app: ``python -m dem_asphalt explore [--port P] [--no-browser]``.

The page is the notebook ``explore.ipynb`` shipped beside this module, rendered by Voilà with its
code hidden; its one code cell calls ``explorer_app()``, i.e. the same widget code the notebooks
use (widgets.py). Voilà serves on 127.0.0.1 only.
"""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

__all__ = ["explorer_app", "notebook_path", "voila_command", "free_port", "serve"]


def explorer_app():
    """The three explorers under their headings, in one column."""
    import ipywidgets as w

    from .widgets import contact_explorer, mix_explorer, weibull_explorer

    def heading(text, sub):
        return w.HTML(f"<h3 style='margin:12px 0 2px 0'>{text}</h3><div style='color:#555'>{sub}</div>")

    return w.VBox([
        heading("One contact", "two stones of radius 4 mm whose films just touch; the centres approach "
                "along the drawn history (each law in its own panel)"),
        contact_explorer(),
        heading("Weibull strength of a stone", "paper Eq 7 and 8: the stress of a contact with an equal "
                "stone is F / R0s², R0s = r/2"),
        weibull_explorer(),
        heading("Mix design", "the stones above the cut-off in a specimen, their film thickness (Eq 1), "
                "φ_b and the paper's air voids"),
        mix_explorer(),
    ])


def notebook_path() -> Path:
    return Path(__file__).with_name("explore.ipynb")


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def voila_command(port: int, *, open_browser: bool = False) -> list[str]:
    """The Voilà command line that serves the app on 127.0.0.1:port."""
    if not isinstance(port, int) or isinstance(port, bool) or not 1 <= port <= 65535:
        raise ValueError(f"port = {port!r} is outside the valid range: integers in [1, 65535]")
    cmd = [sys.executable, "-m", "voila", str(notebook_path()), f"--port={port}", "--Voila.ip=127.0.0.1",
           "--theme=light"]
    if not open_browser:
        cmd.append("--no-browser")
    return cmd


def serve(port: int | None = None, *, open_browser: bool = True) -> int:
    """Run Voilà in the foreground until it is stopped (Ctrl-C); returns its exit status."""
    port = free_port() if port is None else port
    cmd = voila_command(port, open_browser=open_browser)
    print(f"explorers at http://127.0.0.1:{port}/ (Ctrl-C stops)", file=sys.stderr, flush=True)
    try:
        return subprocess.call(cmd)
    except KeyboardInterrupt:
        return 0
