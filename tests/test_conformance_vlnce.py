"""The paper profile on real files: VLN-CE's nDTW on R2R-CE val_unseen, FG-R2R as published (its defects included),
and the R2R-CE test-split format. Files come from ../shared/data (or ROUTE2STEP_CONFORMANCE_DATA); nothing is copied
into the repository: derived files are written under pytest's tmp_path."""
import json
import math
import warnings

import numpy as np
import pytest

from route2step.data import DataError, load_split, read_episodes, read_fgr2r, read_json, write_json
from route2step.metrics import resampled_ndtw, vlnce_ndtw


@pytest.fixture(scope='module')
def r2r(shared_data):
    return load_split(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz',
                      shared_data / 'r2r_vlnce/val_unseen/val_unseen_gt.json.gz')


def _dtw_loops(q, r):
    "The textbook O(NM) recurrence, written independently of metrics.dtw_distance."
    D = [[math.inf] * (len(r) + 1) for _ in range(len(q) + 1)]
    D[0][0] = 0.0
    for i in range(1, len(q) + 1):
        for j in range(1, len(r) + 1):
            c = math.dist(q[i - 1], r[j - 1])
            D[i][j] = c + min(D[i - 1][j], D[i][j - 1], D[i - 1][j - 1])
    return D[-1][-1]


def test_every_episode_carries_its_gt_locations(r2r):
    for e in r2r.episodes:
        assert np.array_equal(e.gt_locations, r2r.gt[e.episode_id].locations)


def test_vlnce_ndtw_of_the_gt_trajectories_is_one_and_the_resampled_one_is_not(r2r):
    new = np.array([vlnce_ndtw(r2r.trajectories[e.episode_id].positions, e.gt_locations) for e in r2r.episodes])
    old = np.array([resampled_ndtw(r2r.trajectories[e.episode_id].positions, e.reference_path) for e in r2r.episodes])
    assert np.all(new == 1.0)                          # VLN-CE's definition: the gt run is a perfect match
    # the former definition never gives the gt run full marks: its mean, min and max over the 1839 episodes, to 1e-9
    assert len(old) == 1839
    assert (old.mean(), old.min(), old.max()) == pytest.approx((0.9512695525, 0.4915945003, 0.9926073336), abs=1e-9)


def test_vlnce_ndtw_matches_an_independent_dtw_on_real_paths(r2r):
    "The reference path, run as if it were an agent's positions, against the gt locations (first 25 episodes)."
    for e in r2r.episodes[:25]:
        g = e.gt_locations.tolist()
        want = math.exp(-_dtw_loops(e.reference_path.tolist(), g) / (3.0 * len(g)))
        assert math.isclose(vlnce_ndtw(e.reference_path, e.gt_locations), want, rel_tol=1e-12)


def test_fastdtw_as_vlnce_default_config_never_scores_higher(r2r):
    pytest.importorskip('fastdtw', reason="fastdtw (route2step[vlnce]) not installed")
    for e in r2r.episodes[:25]:
        exact, fast = vlnce_ndtw(e.reference_path, e.gt_locations), vlnce_ndtw(e.reference_path, e.gt_locations, dtw='fastdtw')
        assert fast <= exact + 1e-12 and exact - fast < 0.05


def _fgr2r_file(shared_data, name):
    p = shared_data / 'fgr2r' / name
    if not p.exists(): pytest.skip(f"{p} not found (FG-R2R {name} is not among the conformance files here)")
    return p


def test_real_fgr2r_val_unseen_reads_with_nothing_skipped(shared_data):
    with warnings.catch_warnings():
        warnings.simplefilter('error')                  # a clean file gives no warning
        anns = read_fgr2r(shared_data / 'fgr2r/FGR2R_val_unseen.json')
    assert len(anns) == 2349 and anns.skipped == []


def test_a_real_file_with_val_seens_defect_loads_without_that_path(shared_data, tmp_path):
    "FG-R2R val_seen's path 757 has 4 instructions, 3 new_instructions and 3 chunk_view; the same defect in val_unseen."
    data = read_json(shared_data / 'fgr2r/FGR2R_val_unseen.json')
    k = next(i for i, r in enumerate(data) if len(r['instructions']) == 3)
    bad = data[k]
    data[k] = {**bad, 'instructions': bad['instructions'] + ['One more instruction with no sub-instructions.']}
    write_json(tmp_path / 'FGR2R_val_unseen.json', data)
    with pytest.warns(UserWarning, match=rf"skipped 1 inconsistent path\(s\).*path {bad['path_id']}: 4 instructions, 3 new_instructions, 3 chunk_view"):
        anns = read_fgr2r(tmp_path / 'FGR2R_val_unseen.json')
    assert len(anns) == 2349 - 3 and anns.skipped == [(f"path {bad['path_id']}", '4 instructions, 3 new_instructions, 3 chunk_view entries')]
    assert all(a.key != str(bad['path_id']) for a in anns)
    with pytest.raises(DataError, match=r"1 inconsistent path\(s\) \(strict mode refuses the file\)"):
        read_fgr2r(tmp_path / 'FGR2R_val_unseen.json', strict=True)


def test_real_fgr2r_val_seen_skips_path_757(shared_data):
    p = _fgr2r_file(shared_data, 'FGR2R_val_seen.json')
    with pytest.warns(UserWarning, match='path 757: 4 instructions, 3 new_instructions, 3 chunk_view'):
        anns = read_fgr2r(p)
    assert anns.skipped == [('path 757', '4 instructions, 3 new_instructions, 3 chunk_view entries')] and len(anns) == 1017


def test_fgr2r_without_sub_paths_says_so(shared_data, tmp_path):
    "FG-R2R test has new_instructions but no chunk_view (and one viewpoint per path): built here from val_unseen."
    data = [{**{k: v for k, v in r.items() if k != 'chunk_view'}, 'path': r['path'][:1]}
            for r in read_json(shared_data / 'fgr2r/FGR2R_val_unseen.json')]
    write_json(tmp_path / 'FGR2R_test.json', data)
    with pytest.raises(DataError, match="FGR2R_test.json: no record has 'chunk_view'.*test split publishes sub-instructions without sub-paths"):
        read_fgr2r(tmp_path / 'FGR2R_test.json')


def test_r2r_ce_test_split_format_loads_for_inference(shared_data, tmp_path):
    "R2R-CE test episodes have no goals, reference_path or info (and no gt file): val_unseen stripped to that shape."
    src = read_json(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz')
    test = {**src, 'episodes': [{k: v for k, v in r.items() if k not in ('goals', 'reference_path', 'info')} for r in src['episodes']]}
    write_json(tmp_path / 'test.json.gz', test)
    sp = load_split(tmp_path / 'test.json.gz')
    assert sp.is_test and len(sp.episodes) == 1839 and sp.gt == {} and sp.trajectories == {}
    assert not any(e.has_goal for e in sp.episodes)
    assert sp.episodes.by_id()['1'].instruction_text == read_episodes(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz').by_id()['1'].instruction_text
