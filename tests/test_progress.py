"""Progress outside a terminal: plain lines at every tenth, no false total while settling."""

import io
import sys

from dem_asphalt import progress


def test_a_log_gets_one_line_per_tenth_and_the_last_one_at_the_end():
    buf = io.StringIO()
    bar = progress.LineProgress(1000, "gyratory", stream=buf)
    for _ in range(100):
        bar.update(10)
    lines = buf.getvalue().splitlines()
    assert [ln.split(":")[1].split("%")[0].strip() for ln in lines] == [str(10 * k) for k in range(1, 11)]
    assert lines[-1].startswith("gyratory: 100 % (1000/1000 step)")


def test_without_a_total_it_counts_and_says_what_it_waits_for():
    buf = io.StringIO()
    bar = progress.LineProgress(None, "settling", stream=buf, interval=0.0)
    bar.set_postfix_str("E_kin = 3.2 x its threshold")
    bar.update(1000)
    assert buf.getvalue().strip().startswith("settling: 1000 step")
    assert "E_kin = 3.2 x its threshold" in buf.getvalue() and "%" not in buf.getvalue()


def test_the_bar_is_off_when_asked_and_plain_lines_without_a_terminal(monkeypatch):
    assert isinstance(progress.progress_bar(10, "x", enabled=False), progress._Off)
    monkeypatch.setenv("TQDM_DISABLE", "1")
    assert isinstance(progress.progress_bar(10, "x"), progress._Off)
    monkeypatch.delenv("TQDM_DISABLE")
    monkeypatch.delitem(sys.modules, "ipykernel", raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())       # not a terminal
    assert isinstance(progress.progress_bar(10, "x"), progress.LineProgress)


def test_a_resumed_run_estimates_the_time_left_from_the_steps_it_made_itself(monkeypatch):
    # 600 of 1000 steps done before the stop; after the resume 100 steps take 10 s, so the 300
    # left take 30 s (counting the 600 as done in those 10 s would say 4 s)
    clock = [0.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: clock[0])
    buf = io.StringIO()
    bar = progress.LineProgress(1000, "gyratory", stream=buf, initial=600)
    clock[0] = 10.0
    bar.update(100)
    assert buf.getvalue().splitlines() == ["gyratory: 70 % (700/1000 step) 10 s, about 30 s left"]


def test_a_long_tenth_gets_a_line_every_heartbeat_between_the_tenths(monkeypatch):
    # 1000 steps of 1 s each: the tenths at 100, 200, ... s and, with a heartbeat of 30 s, a line
    # at 30, 60, 90 s between them (with one decimal: a heartbeat line is not a tenth)
    clock = [0.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: clock[0])
    buf = io.StringIO()
    bar = progress.LineProgress(1000, "gyratory", stream=buf, heartbeat=30.0)
    for _ in range(200):
        clock[0] += 1.0
        bar.update(1)
    assert [ln.split(":")[1].split("%")[0].strip() for ln in buf.getvalue().splitlines()] == [
        "3.0", "6.0", "9.0", "10", "13.0", "16.0", "19.0", "20"]
    assert buf.getvalue().splitlines()[0] == "gyratory: 3.0 % (30/1000 step) 30 s, about 970 s left"
