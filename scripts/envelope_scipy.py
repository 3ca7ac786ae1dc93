#!/usr/bin/env python3
"""The scipy side of the envelope benchmark (scripts/bench-envelope).

The same chain as ballpass's Analyzer, in the usual scipy way: FFT band-pass
(rfft, zero outside the band, irfft), scipy.signal.hilbert for the analytic
signal, squared envelope, its spectrum with np.fft, and fault location: for
BPFO, BPFI, BSF, 2xBSF, FTF and shaft the strongest bin within +-15 % of the
kinematic value, refined by parabolic interpolation, plus 5 harmonics of each
fault. Rows are processed in chunks (vectorised along axis 1) by a pool of
worker processes, one per core, so that scipy uses the same cores as rayon.

    python3 scripts/envelope_scipy.py batch.npy --fs 50000 --band 5000:15000 \
        --faults SHAFT,BPFO,BPFI,BSF,FTF [--workers 2] [--repeat 2]
"""
import argparse
import multiprocessing as mp
import os
import time

import numpy as np
import scipy.fft
import scipy.signal

_X = None


def _init(path):
    global _X
    _X = np.load(path, mmap_mode="r")


def _peak(P, df, f, window):
    lo = max(2, int(np.floor(f * (1 - window) / df)))
    hi = min(len(P) - 2, int(np.ceil(f * (1 + window) / df)))
    if lo >= hi:
        return np.nan
    k = lo + int(np.argmax(P[lo:hi + 1]))
    a, b, c = P[k - 1], P[k], P[k + 1]
    den = a - 2 * b + c
    d = 0.5 * (a - c) / den if den != 0 else 0.0
    return (k + d) * df


def _chunk(args):
    start, stop, fs, lo_hz, hi_hz, faults, window = args
    x = np.asarray(_X[start:stop], dtype=np.float64)
    n = x.shape[1]
    df = fs / n
    X = scipy.fft.rfft(x - x.mean(axis=1, keepdims=True), axis=1)
    klo, khi = int(np.ceil(lo_hz / df)), int(np.floor(hi_hz / df)) + 1
    X[:, :klo] = 0
    X[:, khi:] = 0
    xb = scipy.fft.irfft(X, n, axis=1)
    z = scipy.signal.hilbert(xb, axis=1)
    e = np.abs(z) ** 2
    E = np.fft.rfft(e - e.mean(axis=1, keepdims=True), axis=1)
    P = np.abs(E) ** 2
    shaft, bpfo, bpfi, bsf, ftf = faults
    out = []
    for row in P:
        located = {}
        for name, f in (("bpfo", bpfo), ("bpfi", bpfi), ("bsf", bsf), ("2bsf", 2 * bsf), ("ftf", ftf), ("shaft", shaft)):
            f0 = _peak(row, df, f, window)
            located[name] = f0
            if name in ("bpfo", "bpfi", "bsf"):
                # Harmonics, each searched near h x the located fundamental.
                for h in range(2, 6):
                    _peak(row, df, h * f0, 0.002 + 2 * df / (h * f0))
        out.append(located["bpfo"])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("npy")
    ap.add_argument("--fs", type=float, required=True)
    ap.add_argument("--band", required=True, help="LO:HI in Hz")
    ap.add_argument("--faults", required=True, help="shaft,bpfo,bpfi,bsf,ftf in Hz")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--chunk", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    lo, hi = (float(v) for v in a.band.split(":"))
    faults = [float(v) for v in a.faults.split(",")]
    rows = np.load(a.npy, mmap_mode="r").shape[0]
    n = np.load(a.npy, mmap_mode="r").shape[1]
    tasks = [(s, min(s + a.chunk, rows), a.fs, lo, hi, faults, 0.15) for s in range(0, rows, a.chunk)]
    best = float("inf")
    with mp.get_context("fork").Pool(a.workers, initializer=_init, initargs=(a.npy,)) as pool:
        pool.map(_chunk, tasks[: a.workers])  # warm-up: imports, page cache, FFT caches
        for _ in range(max(1, a.repeat)):
            t = time.perf_counter()
            bpfo = [v for part in pool.map(_chunk, tasks) for v in part]
            best = min(best, time.perf_counter() - t)
    per_s = rows / best
    print(f"scipy {scipy.__version__} / numpy {np.__version__}: {rows} signals x {n} samples, {a.workers} worker processes: "
          f"best of {a.repeat} {best:.3f} s -> {per_s:.1f} signals/s; median located BPFO {np.nanmedian(bpfo):.3f} Hz")
    print(f"SCIPY_SIGNALS_PER_S={per_s:.3f}")


if __name__ == "__main__":
    main()
