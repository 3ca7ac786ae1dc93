"""A PyTorch data set that simulates bearings on the fly.

``SimulatedBearings`` yields ``(signal, label)`` pairs, each from its own
simulation: example ``i`` is of class ``classes[i % len(classes)]`` and
draws every ``ranges`` key uniformly from a generator seeded by
``(seed, i)`` alone, so an epoch is the same whatever the number of
workers, and any example can be rebuilt by its index. In a ``DataLoader``
with ``num_workers > 0`` each worker process simulates every
``num_workers``-th example.

PyTorch is imported when the class is first used, not with ``ballpass``;
without it the class is a plain iterable of numpy arrays.

>>> from ballpass.torch import SimulatedBearings
>>> ds = SimulatedBearings(8, ranges={"operating.shaft_rpm": (3000, 6000)},
...                        set={"simulation.duration_s": 0.05})
>>> loader = torch.utils.data.DataLoader(ds, batch_size=4, num_workers=2)
"""

from __future__ import annotations

from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple

import numpy as np

__all__ = ["SimulatedBearings"]


class _SimulatedBearings:
    """Simulated vibration examples, labelled by fault class.

    - ``length``: examples per epoch;
    - ``classes``: ``healthy`` (no defect) or a defect race (``outer``,
      ``inner``, ``ball``); the label is the class's index;
    - ``ranges``: ``{"section.key": (lo, hi)}`` drawn per example;
    - ``case``, ``set``: the base case (as for :func:`ballpass.simulate`);
    - ``signal``: which of the run's signals to yield;
    - ``backend``: where each example runs (``cpu``: the f64 reference);
    - ``transform``: applied to each signal (a float32 numpy array) before
      it becomes a tensor;
    - ``return_info``: yield ``(signal, label, info)`` with the drawn values
      and the run's summary.
    """

    def __init__(
        self,
        length: int,
        classes: Sequence[str] = ("healthy", "outer", "inner", "ball"),
        ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
        case: Any = None,
        set: Optional[Mapping[str, Any]] = None,
        seed: int = 0,
        signal: str = "housing_acceleration_y",
        backend: str = "cpu",
        transform: Any = None,
        return_info: bool = False,
    ):
        if length < 1:
            raise ValueError(f"length = {length}: a data set needs at least 1 example")
        if not classes:
            raise ValueError("classes: give at least one class")
        for c in classes:
            if c not in ("healthy", "outer", "inner", "ball"):
                raise ValueError(f"class {c!r}: one of healthy, outer, inner, ball")
        self.length = int(length)
        self.classes = list(classes)
        self.ranges = {k: (float(lo), float(hi)) for k, (lo, hi) in (ranges or {}).items()}
        self.case = case
        self.set = dict(set or {})
        self.seed = int(seed)
        self.signal = signal
        self.backend = backend
        self.transform = transform
        self.return_info = return_info

    def __len__(self) -> int:
        return self.length

    def draw(self, i: int) -> Tuple[int, Dict[str, Any]]:
        """Example ``i``'s label and overrides, from ``(seed, i)`` alone."""
        if not 0 <= i < self.length:
            raise IndexError(f"example {i} of {self.length}")
        rng = np.random.default_rng([self.seed, i])
        label = i % len(self.classes)
        ov = dict(self.set)
        for k, (lo, hi) in self.ranges.items():
            ov[k] = float(rng.uniform(lo, hi))
        c = self.classes[label]
        ov["defect.race"] = "none" if c == "healthy" else c
        return label, ov

    def example(self, i: int):
        """Simulates example ``i``: ``(signal, label)`` (``, info``)."""
        from . import simulate

        label, ov = self.draw(i)
        r = simulate(self.case, set=ov, backend=self.backend)
        x = np.asarray(r.signals[self.signal], dtype=np.float32)
        if self.transform is not None:
            x = self.transform(x)
        x = _tensor(x)
        if self.return_info:
            return x, label, {"index": i, "class": self.classes[label], "set": ov, "summary": r.summary}
        return x, label

    def __getitem__(self, i: int):
        return self.example(i)

    def indices(self) -> range:
        """This worker's share of the epoch (all of it outside a DataLoader)."""
        info = _worker_info()
        if info is None:
            return range(self.length)
        return range(info.id, self.length, info.num_workers)

    def __iter__(self) -> Iterator[Any]:
        for i in self.indices():
            yield self.example(i)


def _torch():
    try:
        import torch
    except ImportError:
        return None
    return torch


def _tensor(x: np.ndarray):
    t = _torch()
    return t.from_numpy(np.ascontiguousarray(x)) if t is not None else x


def _worker_info():
    t = _torch()
    return t.utils.data.get_worker_info() if t is not None else None


_class = None


def __getattr__(name: str):
    # Built on first use: an IterableDataset when PyTorch is there.
    global _class
    if name != "SimulatedBearings":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    if _class is None:
        t = _torch()
        bases = (_SimulatedBearings, t.utils.data.IterableDataset) if t is not None else (_SimulatedBearings,)
        _class = type("SimulatedBearings", bases, {"__module__": __name__, "__qualname__": "SimulatedBearings", "__doc__": _SimulatedBearings.__doc__})
    return _class
