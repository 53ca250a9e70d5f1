"""Every random stream a training loop draws from, kept with its checkpoint, so a resumed run
draws what the uninterrupted one would have and ends bitwise the same.

A loop draws from torch's global generator (dropout) and from one stream of its own that orders
the data: a ``torch.Generator`` or a numpy ``Generator``. ``RandomState.capture`` takes them at
a checkpoint, ``save`` writes ``random_state.json`` beside the optimiser, and on resume ``load``
and ``restore`` put them back. A checkpoint without the file (written before it was kept) loads
as None, and the loop then reseeds as it always did: it resumes, just not bitwise.
"""

from __future__ import annotations

import base64
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from core.errors import InputFileError

FILE = "random_state.json"


def _encode(state: torch.Tensor) -> str:
    return base64.b64encode(state.numpy().tobytes()).decode("ascii")


def _decode(text: str) -> torch.Tensor:
    return torch.frombuffer(bytearray(base64.b64decode(text, validate=True)), dtype=torch.uint8)


@dataclass(frozen=True)
class RandomState:
    torch_global: str
    """torch's global generator state (``torch.get_rng_state``), base64."""
    generator: str | None = None
    """The loop's ``torch.Generator`` state, base64 (None: it has none)."""
    numpy: dict | None = None
    """The loop's numpy ``Generator``'s ``bit_generator.state`` (None: it has none)."""
    drawn: int = 0
    """Batches already drawn since ``generator`` was taken, for a loop that takes it at the
    start of each epoch (a data loader's shuffle): the resumed loop skips as many."""

    @classmethod
    def capture(
        cls,
        generator: torch.Generator | torch.Tensor | None = None,
        numpy_rng: np.random.Generator | None = None,
        drawn: int = 0,
    ) -> RandomState:
        """Now, for torch's global generator; ``generator`` is the loop's, or a state taken
        from it earlier (``Generator.get_state()``)."""
        if isinstance(generator, torch.Generator):
            generator = generator.get_state()
        return cls(
            torch_global=_encode(torch.get_rng_state()),
            generator=None if generator is None else _encode(generator),
            numpy=None if numpy_rng is None else numpy_rng.bit_generator.state,
            drawn=drawn,
        )

    def restore(
        self,
        generator: torch.Generator | None = None,
        numpy_rng: np.random.Generator | None = None,
    ) -> None:
        """Put the states back into torch's global generator and the loop's own."""
        torch.set_rng_state(_decode(self.torch_global))
        if generator is not None and self.generator is not None:
            generator.set_state(_decode(self.generator))
        if numpy_rng is not None and self.numpy is not None:
            numpy_rng.bit_generator.state = self.numpy

    def save(self, folder: Path) -> None:
        (Path(folder) / FILE).write_text(json.dumps(asdict(self)))

    @classmethod
    def load(cls, folder: Path) -> RandomState | None:
        """The checkpoint's state; None when it keeps none; a damaged file is an
        InputFileError naming it."""
        path = Path(folder) / FILE
        if not path.is_file():
            return None
        try:
            data = json.loads(path.read_text())
            state = cls(**data)
            if not isinstance(state.drawn, int) or state.drawn < 0:
                raise ValueError(f"drawn {state.drawn!r}, not a count")
            size = torch.get_rng_state().numel()
            for text in (state.torch_global, state.generator):
                if text is not None and _decode(text).numel() != size:
                    raise ValueError(
                        f"a generator state of {_decode(text).numel()} bytes, not {size}"
                    )
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputFileError(path, f"unreadable random state ({exc})") from None
        return state
