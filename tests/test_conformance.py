"""Conformance with the real public files (R2R-CE val_unseen, its gt, FG-R2R val_unseen) in ../shared/data."""
import math
from collections import Counter

import numpy as np
import pytest

from route2step.core import MOVE_FORWARD, STOP, Alignment, heading_from_quaternion, semantic_waypoints
from route2step.data import (join_annotations, load_split, read_episodes, read_fgr2r, read_gt, reconstruct_trajectory,
                             write_episodes, write_gt, read_json)
from route2step.provenance import sha256_file


@pytest.fixture(scope='module')
def r2r(shared_data):
    return load_split(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz',
                      shared_data / 'r2r_vlnce/val_unseen/val_unseen_gt.json.gz')


def test_checksums_match_the_shared_readme(shared_data):
    sums = dict(reversed(line.split()) for line in (shared_data / 'SHA256SUMS').read_text().splitlines() if line.strip())
    for rel, digest in sums.items():
        assert sha256_file(shared_data / rel) == digest, rel


def test_all_val_unseen_episodes_load(r2r):
    assert len(r2r.episodes) == 1839
    assert len({e.scene_id for e in r2r.episodes}) == 11
    assert len({e.trajectory_id for e in r2r.episodes}) == 613
    assert r2r.missing_gt == []
    ep = r2r.episodes.by_id()['1']
    assert ep.scan == 'zsNo4HB9uLZ' and ep.trajectory_id == '15'
    assert math.isclose(math.degrees(ep.start_heading), 60.0, abs_tol=1e-9)
    assert math.isclose(ep.geodesic_distance, 7.9608235359191895)


def test_rotations_are_pure_yaw_and_heading_matches_quaternion(r2r):
    for e in r2r.episodes:
        q = e.start_rotation
        assert abs(q[0]) < 1e-6 and abs(q[2]) < 1e-6
        assert math.isclose(e.start_heading, heading_from_quaternion(q))


def test_every_gt_trajectory_rebuilds(r2r):
    assert len(r2r.trajectories) == 1839
    for eid, tr in r2r.trajectories.items():
        gt = r2r.gt[eid]
        assert tr.forward_count == gt.forward_steps
        assert np.array_equal(tr.positions[-1], gt.locations[-1])
        assert np.array_equal(tr.positions[0], r2r.episodes.by_id()[eid].start_position)
        assert tr.actions[-1] == STOP and tr.T == len(gt.actions)
        # turns never move the agent; forward steps move it (they can climb stairs, so >= 0.25 m in 3-D is allowed)
        step = np.linalg.norm(np.diff(tr.positions, axis=0), axis=1)
        fwd = tr.actions[:-1] == MOVE_FORWARD
        assert np.all(step[~fwd] == 0)
        assert np.all(step[fwd] > 0.2)


def test_episode_and_gt_round_trip(r2r, tmp_path):
    write_episodes(tmp_path / 'val_unseen.json.gz', r2r.episodes)
    write_gt(tmp_path / 'val_unseen_gt.json.gz', r2r.gt)
    src = read_json(r2r.episodes.path)
    out = read_json(tmp_path / 'val_unseen.json.gz')
    assert out == src                                    # every field, every type, every value
    again = load_split(tmp_path / 'val_unseen.json.gz')
    assert again.episodes.episodes == r2r.episodes.episodes
    assert all(again.trajectories[k] == v for k, v in r2r.trajectories.items())


def test_fgr2r_joins_every_r2r_ce_val_unseen_instruction(shared_data, r2r):
    anns = read_fgr2r(shared_data / 'fgr2r/FGR2R_val_unseen.json')
    assert len({a.key for a in anns}) == 783
    j = join_annotations(r2r.episodes, anns)
    assert len(j.joined) == 1839                         # every R2R-CE val_unseen instruction
    assert j.episodes_without_annotation == []
    assert len({a.key for a in j.joined.values()}) == 613
    paths_not_in_ce = {a.key for a in j.unjoined['path not in episodes']}
    assert len(paths_not_in_ce) == 783 - 613
    assert set(j.unjoined) == {'path not in episodes'}
    eps = r2r.episodes.by_id()
    for eid, a in j.joined.items():
        n_vp = len(eps[eid].reference_path)
        assert a.n_viewpoints == n_vp
        assert a.chunks[0][0] == 1 and a.chunks[-1][1] == n_vp          # chunks span the whole path
        for (a0, b0), (a1, _) in zip(a.chunks, a.chunks[1:]):
            assert a1 >= a0 and a1 <= b0 + 1                           # ordered, no gap between sub-paths
    n_sub = Counter(len(a.sub_instructions) for a in j.joined.values())
    assert min(n_sub) >= 1 and sum(k * v for k, v in n_sub.items()) / 1839 == pytest.approx(3.64, abs=0.01)


def test_alignment_over_a_real_trajectory(r2r):
    tr = r2r.trajectories['1']
    n = 3
    b = np.linspace(0, tr.T, n + 1).round().astype(int)
    al = Alignment(['a', 'b', 'c'], b)
    wps = semantic_waypoints(tr, al)
    assert wps[-1] == tr.pose(tr.T - 1)
    assert [al.active_index(t) for t in (0, tr.T - 1)] == [0, 2]


def test_fgr2r_projects_onto_every_r2r_ce_trajectory(shared_data, r2r):
    "Every joined FG-R2R instruction maps onto its R2R-CE gt trajectory: monotone, non-empty segments covering every frame."
    from route2step.alignment.mapping import map_annotations
    j = join_annotations(r2r.episodes, read_fgr2r(shared_data / 'fgr2r/FGR2R_val_unseen.json'))
    rep = map_annotations(j.joined, r2r.episodes.by_id(), r2r.trajectories)
    assert rep.counts() == {'mapped': 1839}
    from route2step.alignment.mapping import map_and_refine
    refined, counts = map_and_refine(j.joined, r2r.episodes.by_id(), r2r.trajectories)
    assert counts['boundaries'] == sum(al.n - 1 for al in rep.alignments.values()) == 4848
    assert (counts['moved_by_turn_refinement'], counts['boundaries']) == (603, 4848)     # FG-R2R val_unseen's, pinned
    for al in list(rep.alignments.values()) + list(refined.alignments.values()):
        assert al.boundaries[0] == 0 and all(x < y for x, y in zip(al.boundaries, al.boundaries[1:]))
    for eid, al in rep.alignments.items():
        assert al.T == r2r.trajectories[eid].T and al.n == len(j.joined[eid].sub_instructions)
        assert all(x < y for x, y in zip(al.boundaries, al.boundaries[1:]))
