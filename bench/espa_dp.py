"""Benchmark of E-SPA's dynamic program (issue: E-SPA). Writes results/bench/espa_dp.json.

  ms_r2r / ms_rxr                   one alignment from given frame costs, R2R-sized (T = 60, n = 6) and RxR-sized
                                    (T = 250, n = 15), with the fast DP (numba when installed, else numpy)
  ms_r2r_numpy / ms_rxr_numpy       the same with the numpy backend
  ms_r2r_reference / ms_rxr_reference   the plain pure-Python triple loop of tests/espa_reference.py run on the cost
                                    matrix as given (a numpy array: element access from Python, the straightforward setting)
  ms_*_reference_lists              the same loop on nested Python lists (the fastest pure-Python form)
  ms_*_batch                        per alignment when 2,000 problems go through dp_segments_batch in one call (numba,
                                    parallel over the cores): how a split is aligned at scale
  speedup_r2r / speedup_rxr         reference / fast (single call); *_batch the same per alignment in a batch; *_vs_lists
                                    against the list form; optima checked identical
Run: make bench, or python bench/espa_dp.py."""
import sys, time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'tests'))
from espa_reference import reference_dp
from route2step.alignment.espa import dp_backend, dp_segments, dp_segments_batch
from route2step.provenance import write_bench


def timed(fn, min_time=0.5, max_reps=100_000):
    fn()                                        # warm up (numba compiles on the first call)
    reps, t = 0, 0.0
    t0 = time.perf_counter()
    while t < min_time and reps < max_reps:
        fn(); reps += 1; t = time.perf_counter() - t0
    return 1000 * t / reps


fig = {'dp_backend': dp_backend()}
for name, (T, n) in {'r2r': (60, 6), 'rxr': (250, 15)}.items():
    rng = np.random.default_rng(0)
    Ls = [rng.random((T, n)) * 3 for _ in range(5)]
    for L in Ls:                                # identical optimum, every time
        ref_b, ref_c = reference_dp(L.tolist())
        for backend in {'numpy', dp_backend()}:
            r = dp_segments(L, backend=backend)
            assert r.boundaries == ref_b and abs(r.cost - ref_c) < 1e-9, (name, backend)
    fig[f'ms_{name}'] = timed(lambda: dp_segments(Ls[0]))
    fig[f'ms_{name}_numpy'] = timed(lambda: dp_segments(Ls[0], backend='numpy'))
    batch = [rng.random((T, n)) * 3 for _ in range(2000)]
    assert [r.boundaries for r in dp_segments_batch(batch[:20])] == [dp_segments(L).boundaries for L in batch[:20]]
    fig[f'ms_{name}_batch'] = timed(lambda: dp_segments_batch(batch), min_time=1.0) / len(batch)
    fig[f'ms_{name}_reference'] = timed(lambda: reference_dp(Ls[0]), min_time=2.0, max_reps=20)
    lists = Ls[0].tolist()
    fig[f'ms_{name}_reference_lists'] = timed(lambda: reference_dp(lists), min_time=2.0, max_reps=50)
    fig[f'speedup_{name}'] = fig[f'ms_{name}_reference'] / fig[f'ms_{name}']
    fig[f'speedup_{name}_vs_lists'] = fig[f'ms_{name}_reference_lists'] / fig[f'ms_{name}']
    fig[f'speedup_{name}_numpy'] = fig[f'ms_{name}_reference'] / fig[f'ms_{name}_numpy']
    fig[f'speedup_{name}_batch'] = fig[f'ms_{name}_reference'] / fig[f'ms_{name}_batch']
    print(f"{name}: fast {fig[f'ms_{name}']:.4f} ms, numpy {fig[f'ms_{name}_numpy']:.3f} ms, reference {fig[f'ms_{name}_reference']:.1f} ms "
          f"(lists {fig[f'ms_{name}_reference_lists']:.1f} ms), batch {fig[f'ms_{name}_batch']:.4f} ms/alignment -> {fig[f'speedup_{name}']:.0f}x, "
          f"batch {fig[f'speedup_{name}_batch']:.0f}x (vs lists {fig[f'speedup_{name}_vs_lists']:.0f}x)", flush=True)
path = write_bench('espa_dp', fig, goals={'speedup_r2r': '>= 1000 (identical optimum)', 'speedup_rxr': '>= 1000 (identical optimum)',
                          'speedup_r2r_batch': '>= 1000', 'speedup_rxr_batch': '>= 1000'},
                   notes='one alignment from given frame costs; includes prefix sums and backtracking')
print(path)
