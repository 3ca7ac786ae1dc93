"""The on-the-fly data set: reproducible per index, split over workers."""

import numpy as np
import pytest

import ballpass.torch as bt

SHORT = {"simulation.settle_s": 0.005, "simulation.duration_s": 0.01}


def make(**kw):
    return bt.SimulatedBearings(4, classes=("healthy", "outer"), ranges={"operating.shaft_rpm": (6000, 9000)}, set=SHORT, seed=5, **kw)


def test_examples_are_labelled_and_seeded_by_index():
    ds = make(return_info=True)
    assert len(ds) == 4
    x1, y1, info1 = ds.example(1)
    x1b, y1b, _ = make(return_info=True).example(1)
    assert y1 == y1b == 1 and info1["class"] == "outer" and info1["set"]["defect.race"] == "outer"
    assert np.array_equal(np.asarray(x1), np.asarray(x1b))
    x0, y0, info0 = ds.example(0)
    assert y0 == 0 and info0["set"]["defect.race"] == "none"
    assert info0["set"]["operating.shaft_rpm"] != info1["set"]["operating.shaft_rpm"]
    assert 6000 <= info0["set"]["operating.shaft_rpm"] <= 9000
    assert [y for _, y in make()] == [0, 1, 0, 1]
    with pytest.raises(ValueError, match="class"):
        bt.SimulatedBearings(2, classes=("cracked",))


def test_a_data_loader_with_workers_gives_one_epoch():
    torch = pytest.importorskip("torch", reason="PyTorch is not installed: the DataLoader part is skipped (the data set itself is tested without it)")
    ds = make()
    assert isinstance(ds, torch.utils.data.IterableDataset)
    labels = []
    for x, y in torch.utils.data.DataLoader(ds, batch_size=None, num_workers=2):
        assert x.dtype == torch.float32
        labels.append(int(y))
    assert sorted(labels) == [0, 0, 1, 1]
