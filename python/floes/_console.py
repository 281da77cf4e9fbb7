"""Small helpers of the command line shared by ``floes run`` and the studies (a low module, so that
floes.study does not import floes.cli): a duration as text and a positive-integer argument."""

from __future__ import annotations

import argparse


def fmt_time(seconds: float) -> str:
    """A duration [s] as M:SS or H:MM:SS ("--:--" when unknown)."""
    if seconds != seconds or seconds == float("inf"):
        return "--:--"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v} is not allowed; it must be >= 1")
    return v
