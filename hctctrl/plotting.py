"""Matplotlib, imported on demand (the ``plot`` extra), with a headless backend."""

from __future__ import annotations

from typing import Any


def pyplot(what: str = "the figures") -> Any:
    """``matplotlib.pyplot`` with the Agg backend.

    Parameters
    ----------
    what : str
        What needs it, for the error message.

    Raises
    ------
    ImportError
        Without matplotlib, naming the extra to install.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError(f"{what} need(s) matplotlib: pip install 'hctctrl[plot]'") from exc
    return plt
