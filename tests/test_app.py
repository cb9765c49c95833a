"""The app's command line and its parts that need no browser (test_browser.py drives it)."""

import subprocess
import sys

import pytest

from dem_asphalt import app


def test_the_app_notebook_ships_with_the_package_and_calls_the_explorers():
    import nbformat

    nb = nbformat.read(app.notebook_path(), as_version=4)
    code = [c.source for c in nb.cells if c.cell_type == "code"]
    assert code == ["from dem_asphalt.app import explorer_app\n\nexplorer_app()"]


def test_voila_serves_on_loopback_only_and_the_port_is_checked():
    cmd = app.voila_command(8866)
    assert "--Voila.ip=127.0.0.1" in cmd and "--port=8866" in cmd and "--no-browser" in cmd
    for bad in (0, 70000, 1.5, True):
        with pytest.raises(ValueError, match="port"):
            app.voila_command(bad)


def test_explore_on_the_command_line_refuses_a_bad_port_in_one_line():
    r = subprocess.run([sys.executable, "-m", "dem_asphalt", "explore", "--port", "0", "--no-browser"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "python -m dem_asphalt explore: error: port = 0 is outside the valid range: integers in [1, 65535]"]


def test_the_app_holds_the_three_explorers():
    pytest.importorskip("ipywidgets")
    import matplotlib

    matplotlib.use("Agg")
    box = app.explorer_app()
    classes = {c for w in box.children for k in getattr(w, "children", ()) for c in
               getattr(k, "_dom_classes", ())}
    assert {"contact-readout", "weibull-readout", "mix-readout"} <= classes
