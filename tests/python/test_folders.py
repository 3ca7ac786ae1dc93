"""Studies and data sets: the results tables of the runs they write."""

import os

import numpy as np
import pytest

import ballpass

SHORT = {"simulation.settle_s": 0.005, "simulation.duration_s": 0.01}


def col(table, key):
    """A parameter's column: named by its key, or with the dots as underscores."""
    return table[key] if key in table else table[key.replace(".", "_")]


def study_spec():
    return {
        "study": {"preset": "niu2015", "name": "python", "chunk": 1},
        "overrides": SHORT,
        "sweep": [{"key": "operating.shaft_rpm", "values": [6000.0, 9000.0]}],
    }


def test_a_study_from_a_dict_returns_its_table_and_resumes(tmp_path):
    out = tmp_path / "study"
    t = ballpass.study(study_spec(), out=out, backend="cpu")
    rows = len(t["index"])
    assert rows == 2
    assert sorted(col(t, "operating.shaft_rpm")) == [6000.0, 9000.0]
    assert t.attrs["out"] == str(out) and t.attrs["complete"] and t.attrs["ran_chunks"] == 2
    assert t.attrs["summary"]["variants"] == 2
    assert (out / "results.csv").exists()
    again = ballpass.study(study_spec(), out=out, backend="cpu")
    assert again.attrs["skipped_chunks"] == 2 and again.attrs["ran_chunks"] == 0
    try:
        import pandas as pd
    except ImportError:
        assert isinstance(t, dict) and isinstance(t["index"], np.ndarray)
    else:
        assert isinstance(t, pd.DataFrame)


def test_a_study_file_and_its_errors(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(ballpass._native.to_toml(study_spec()))
    t = ballpass.study(f, backend="cpu")
    assert t.attrs["out"] == str(tmp_path / "s_results") and len(t["index"]) == 2
    bad = study_spec()
    bad["study"]["sampels"] = 3
    with pytest.raises(ballpass.CaseError, match="sampels"):
        ballpass.study(bad, out=tmp_path / "bad")
    with pytest.raises(ballpass.CaseError, match="is a file"):
        ballpass.study(study_spec(), out=f)


def test_a_data_set_returns_its_labels_and_signals(tmp_path):
    spec = {
        "dataset": {
            "bearing": "niu2015",
            "classes": ["healthy", "outer"],
            "examples_per_class": 1,
            "seed": 1,
            "sampling_rate_hz": 25600,
            "segment_samples": 1024,
            "segments_per_example": 1,
            "splits": {"train": 1.0, "validation": 0.0, "test": 0.0},
            "ranges": {"operating.shaft_rpm": [6000, 9000]},
            "simulation": {"settle_s": 0.01, "duration_s": 0.05},
        }
    }
    labels = ballpass.dataset(spec, out=tmp_path / "data", backend="cpu")
    assert sorted(labels["class"]) == ["healthy", "outer"]
    x = np.load(labels.attrs["signals"])
    assert x.shape == (2, 1024) and x.dtype == np.float32
    assert labels.attrs["report"]["counts"] is not None and labels.attrs["examples"] == 2
