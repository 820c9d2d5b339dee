"""Progress bars: shown or not as asked, and no tqdm monitor thread (a Ctrl-C inside the bar's lock would leave
the monitor waiting on it, and close() would hang joining it)."""

from __future__ import annotations

import io
import threading

from selfmotion._progress import progress_bar, time_progress_bar


def _monitors() -> list[threading.Thread]:
    return [thread for thread in threading.enumerate() if type(thread).__name__ == "TMonitor" and thread.is_alive()]


def test_a_shown_bar_starts_no_monitor_thread():
    """tqdm's default (monitor_interval 10 s) starts one with the first bar: the deadlock needs it."""
    before = len(_monitors())
    for bar in (progress_bar(10.0, True, desc="work", unit="s", file=io.StringIO()), time_progress_bar(5.0, True)):
        bar.update(1.0)
        assert len(_monitors()) == before and type(bar).monitor_interval == 0
        bar.close()


def test_a_disabled_bar_is_silent():
    bar = progress_bar(1.0, False, desc="x", unit="s")
    bar.update(1.0)
    bar.close()
