"""Figures in the style of the paper (Matplotlib, Agg backend, no screen needed)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
