"""E-SPA's DP against the plain reference loop (tests/espa_reference.py), and E-SPA on the real R2R-CE files."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

sys.path.insert(0, str(Path(__file__).parent))
from espa_reference import reference_dp
from route2step.alignment.espa import dp_backend, dp_segments, align


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 40), st.integers(1, 8), st.integers(0, 10 ** 6), st.floats(0.0, 1.0))
def test_fast_dp_equals_reference(T, n, seed, lam):
    assume(n <= T)
    L = np.random.default_rng(seed).random((T, n)) * 4
    want_b, want_c = reference_dp(L.tolist(), lam)
    for backend in {"numpy", dp_backend()}:
        r = dp_segments(L, lambda_dur=lam, backend=backend)
        assert r.boundaries == want_b
        assert math.isclose(r.cost, want_c, rel_tol=1e-12, abs_tol=1e-9)


@pytest.mark.parametrize('T,n', [(60, 6), (250, 15)])
def test_paper_sizes(T, n):
    L = np.random.default_rng(T).random((T, n))
    assert dp_segments(L).boundaries == reference_dp(L.tolist())[0]


def test_espa_without_frames_on_real_fgr2r(shared_data):
    """E-SPA's action and duration terms (the ones that need no frames) on R2R-CE gt trajectories with FG-R2R's
    sub-instructions: each of the first 300 episodes aligns with no semantic term, and where the instruction opens with a
    turn ("Turn left and ...") the first step holds every turn the trajectory opens with (48 such episodes among them)."""
    from route2step.core import TURN_LEFT, TURN_RIGHT
    from route2step.data import load_split, read_fgr2r, join_annotations
    from route2step.alignment.steps import StepProcessor
    sp = load_split(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz', shared_data / 'r2r_vlnce/val_unseen/val_unseen_gt.json.gz')
    j = join_annotations(sp.episodes, read_fgr2r(shared_data / 'fgr2r/FGR2R_val_unseen.json'))
    proc = StepProcessor()
    turn_led = []
    for eid, ann in list(j.joined.items())[:300]:
        tr = sp.trajectories[eid]
        subs = list(ann.sub_instructions)
        assert len(subs) <= tr.T, eid                          # every one of these can be aligned
        r = align(tr, subs, proc.intents(subs))
        b = r.alignment.boundaries
        assert r.alignment.T == tr.T and r.alignment.n == len(subs) and b[0] == 0 and b[-1] == tr.T
        assert r.cost['sem'] == 0.0 and r.cost['total'] == pytest.approx(r.cost['act'] + r.cost['dur'])
        if len(subs) >= 2 and subs[0].strip().lower().startswith('turn'):
            opening = next((t for t, a in enumerate(tr.actions) if a not in (TURN_LEFT, TURN_RIGHT)), tr.T)
            turn_led.append((eid, opening, int(b[1])))
    assert len(turn_led) == 48
    assert [x for x in turn_led if x[2] < x[1]] == []          # (episode, turns it opens with, first step's end): none cut short


def test_espa_cli_on_the_smoke_world(tmp_path):
    """`route2step espa` aligns a world split (ground-truth steps, no encoder), writes one record per episode, and a
    second run resumes without redoing anything."""
    pytest.importorskip('panda3d')
    import json, subprocess
    from route2step.alignment.espa import read_alignments
    exe = str(Path(sys.executable).with_name('route2step'))
    repo = Path(__file__).resolve().parent.parent
    assert subprocess.run([exe, 'world', '--profile', 'smoke', '--quiet'], cwd=repo, capture_output=True).returncode == 0
    out = tmp_path / 'a.jsonl'
    args = [exe, 'espa', '--profile', 'smoke', '--split', 'val_unseen', '--steps', 'ground-truth', '--no-encoder', '--out', str(out), '--quiet']
    r = subprocess.run(args, cwd=repo, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    recs = read_alignments(out)
    steps = json.loads((repo / 'runs/smoke/world/datasets/R2R_embedded/val_unseen/val_unseen_steps.json').read_text())
    assert set(recs) == {str(s['episode_id']) for s in steps}
    for s in steps:
        rec = recs[str(s['episode_id'])]
        assert list(rec.alignment.sub_instructions) == s['sub_instructions'] and rec.alignment.T == s['boundaries'][-1]
        assert len(rec.waypoints) == rec.alignment.n
    r = subprocess.run(args, cwd=repo, capture_output=True, text=True)
    assert '0 aligned' in r.stdout and f"{len(steps)} already done" in r.stdout
