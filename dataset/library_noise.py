"""Keep the libraries an export drives from printing: encoder statistics always, Hugging Face
``datasets`` progress bars when the caller draws none, and with ``quiet`` also lerobot's log
records and warnings."""

from __future__ import annotations

import importlib
import logging
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

LOGGERS = ("lerobot", "datasets", "huggingface_hub", "libav", "PIL")
"""Python loggers silenced below ERROR while a quiet export runs."""


def silence_encoder() -> None:
    """libx264 / SVT-AV1 print statistics through FFmpeg's own callback, which lerobot
    restores after each video (``av.logging.restore_default_callback``): raise that
    callback's threshold to errors. Process-wide, like the callback itself."""
    import av

    av.logging.set_libav_level(av.logging.ERROR)


@contextmanager
def no_progress_bars() -> Iterator[None]:
    """Hugging Face ``datasets`` progress bars off, restored afterwards."""
    import datasets

    # The module, which ``datasets.utils`` shadows with its class of the same name.
    switch = importlib.import_module("datasets.utils.tqdm")
    bars = datasets.is_progress_bar_enabled()
    pinned = switch.HF_DATASETS_DISABLE_PROGRESS_BARS
    datasets.disable_progress_bars()
    # lerobot wraps its metadata reads in a context that turns the bars back on when it
    # exits; pinned off, as HF_DATASETS_DISABLE_PROGRESS_BARS=1 pins them at import, they stay
    # off through ``save_episode``'s "Map" pass.
    switch.HF_DATASETS_DISABLE_PROGRESS_BARS = True
    try:
        yield
    finally:
        switch.HF_DATASETS_DISABLE_PROGRESS_BARS = pinned
        if bars:
            datasets.enable_progress_bars()


@contextmanager
def library_noise(quiet: bool, *, bars: bool = True) -> Iterator[None]:
    """Silence the encoder; without ``bars`` also the ``datasets`` progress bars (lerobot's
    per-episode "Map" pass); with ``quiet`` the bars, logs below ERROR and warnings.
    Restores the loggers' levels and the progress bars afterwards."""
    silence_encoder()
    if not quiet:
        if bars:
            yield
        else:
            with no_progress_bars():
                yield
        return
    levels = {name: logging.getLogger(name).level for name in LOGGERS}
    for name in LOGGERS:
        logging.getLogger(name).setLevel(logging.ERROR)
    try:
        with no_progress_bars(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        for name, level in levels.items():
            logging.getLogger(name).setLevel(level)
