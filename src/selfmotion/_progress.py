"""Progress bars (tqdm) for computations that may run for more than a few seconds."""

from __future__ import annotations

from typing import Any


class _NoBar:
    """The bar when progress is off: ``update`` and ``close`` do nothing."""

    def update(self, _: float) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: float, enabled: bool | None, *, desc: str, unit: str, **options: Any) -> Any:
    """A tqdm bar of ``total`` (``update(amount)``, ``close()``).

    ``enabled``: ``True`` always (shown at once), ``None`` only when stderr is a
    terminal and after 2 s (so that short runs stay silent), ``False`` never.
    """
    if enabled is False:
        return _NoBar()
    return _bar_class()(total=total, desc=desc, unit=unit, disable=None if enabled is None else False,
                        delay=0.0 if enabled else 2.0, **options)


_BAR: Any = None


def _bar_class() -> Any:
    """tqdm's bar without its monitor thread (``monitor_interval = 0``). A Ctrl-C that lands inside the bar's
    lock (between its two locks' acquires) leaves one held: the monitor then waits on it for ever, and
    ``close()``, joining the monitor, hangs with it (tqdm issues #469, #1751; seen once as a CLI run that never
    ended after SIGINT). The monitor only tunes ``miniters`` for bars updated rarely: ours are not."""
    global _BAR
    if _BAR is None:
        from tqdm.auto import tqdm

        class Bar(tqdm):
            monitor_interval = 0

        _BAR = Bar
    return _BAR


def time_progress_bar(duration: float, enabled: bool | None) -> Any:
    """A tqdm bar over simulated time (s): ``True`` always, ``None`` on a terminal after 2 s, ``False`` never.

    Shared by both engines.
    """
    return progress_bar(duration, enabled, desc="simulating", unit="s", bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s")
