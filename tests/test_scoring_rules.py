"""The scoring and labelling rules, one named test per rule, each against values worked out by hand (written out in the
comments), never against values the code under test computed. tools/mutants.yaml breaks each rule on purpose and
tools/mutation_check.py (`make mutation`) checks that the test named after it then fails.

The corrective-rollout tests run in `GridWorld`, a world without walls and with exact arithmetic (headings in whole
15-degree turns, 0.25 m forward steps along the axes, an expert that closes the x offset first, then the z offset), so
that every state of a rollout can be traced by hand."""
import math

import numpy as np
import pytest

from route2step.core import (STOP, MOVE_FORWARD as F, TURN_LEFT as L, TURN_RIGHT as R, SUCCESS_DISTANCE_M, Alignment, Episode,
                             Pose, Trajectory, forward_vector, rollout_poses, succeeded)
from route2step.metrics import episode_metrics, path_length, vlnce_ndtw

N_, R_ = 'Normal', 'Recovering'


def line(n, step=0.25):
    "n positions along -z, `step` apart, from the origin."
    return np.array([[0.0, 0.0, -step * i] for i in range(n)])


# ---------------------------------------------------------------- VLN-CE metrics

def test_success_needs_distance_strictly_below_3m():
    assert SUCCESS_DISTANCE_M == 3.0
    assert succeeded(2.999, True) and not succeeded(3.0, True) and not succeeded(3.001, True)
    # an episode that stops exactly 3.0 m from the goal fails; at 2.99 m it succeeds
    pos = line(3)
    assert episode_metrics(pos, [5.0, 4.0, 3.0], True, 5.0, None)['SR'] == 0.0
    assert episode_metrics(pos, [5.0, 4.0, 2.99], True, 5.0, None)['SR'] == 1.0


def test_success_needs_the_agent_to_call_stop():
    assert not succeeded(0.0, False) and succeeded(0.0, True)
    # at the goal but without STOP (the step budget ran out): SR, SPL and SDTW are 0, OS still 1
    m = episode_metrics(line(3), [0.5, 0.25, 0.0], False, 0.5, line(3))
    assert (m['SR'], m['SPL'], m['SDTW'], m['OS']) == (0.0, 0.0, 0.0, 1.0)


def test_oracle_success_needs_some_position_strictly_below_3m():
    pos = line(3)
    assert episode_metrics(pos, [5.0, 3.0, 4.0], True, 5.0, None)['OS'] == 0.0     # closest: exactly 3.0 m
    assert episode_metrics(pos, [5.0, 2.99, 4.0], True, 5.0, None)['OS'] == 1.0    # 2.99 m on the way, even if it ends at 4 m


def test_navigation_error_is_the_final_distance_not_the_closest():
    m = episode_metrics(line(3), [10.0, 1.0, 7.0], True, 10.0, None)
    assert m['NE'] == 7.0 and m['SR'] == 0.0 and m['OS'] == 1.0


def test_spl_divides_by_max_of_path_length_and_geodesic():
    # a success that walked 7.5 m of a 10 m geodesic (stopped 2.5 m short): SPL = 10 / max(7.5, 10) = 1, not 10 / 7.5
    pos = line(31)                                                            # 30 steps of 0.25 m = 7.5 m
    d = 10.0 - 0.25 * np.arange(31)                                           # ends at 2.5 m
    m = episode_metrics(pos, d, True, 10.0, None)
    assert m['path_length'] == 7.5 and m['SR'] == 1.0 and m['SPL'] == 1.0
    # a success that walked 12.5 m of a 10 m geodesic: SPL = 10 / 12.5 = 0.8
    m = episode_metrics(line(51), np.full(51, 1.0), True, 10.0, None)       # 50 steps = 12.5 m, stopped 1 m away
    assert m['path_length'] == 12.5 and m['SPL'] == pytest.approx(0.8, abs=1e-12)


def test_spl_is_zero_when_the_episode_fails():
    pos = line(41)                                                            # a straight 10 m walk of a 10 m geodesic
    assert episode_metrics(pos, np.full(41, 4.0), True, 10.0, None)['SPL'] == 0.0     # stopped 4 m away
    assert episode_metrics(pos, np.full(41, 1.0), False, 10.0, None)['SPL'] == 0.0    # close, but no STOP
    assert episode_metrics(pos, np.full(41, 1.0), True, 10.0, None)['SPL'] == 1.0     # the same walk, stopped: 10 / 10


def test_path_length_sums_3d_steps_including_height():
    assert path_length([[0, 0, 0], [0, 3, 4]]) == 5.0                         # a 3-4-5 step, 3 m of it up
    assert path_length([[0, 0, 0], [0, 1, 0], [0, 1, 0], [0, 2, 0]]) == 2.0   # climbing alone: 2 m
    assert path_length([[1, 2, 3]]) == 0.0


def test_ndtw_drops_repeated_positions_before_dtw():
    # one position 1 m off the single gt location, repeated (the agent turned in place): DTW over [that point] = 1,
    # nDTW = exp(-1 / (3 * 1)); counting the repeat would give DTW = 2
    assert vlnce_ndtw([[1, 0, 0], [1, 0, 0]], [[0, 0, 0]]) == pytest.approx(math.exp(-1 / 3), rel=1e-12)
    # the same through episode_metrics, with three repeats
    m = episode_metrics([[1, 0, 0]] * 3, [0.5] * 3, True, 1.0, [[0, 0, 0]])
    assert m['nDTW'] == pytest.approx(math.exp(-1 / 3), rel=1e-12) and m['SDTW'] == pytest.approx(math.exp(-1 / 3), rel=1e-12)


def test_ndtw_is_normalised_by_the_reference_length():
    # one position at the start, two gt locations 3 m apart: DTW = 0 + 3 = 3, nDTW = exp(-3 / (3 * 2)) = exp(-0.5)
    assert vlnce_ndtw([[0, 0, 0]], [[0, 0, 0], [0, 0, -3]]) == pytest.approx(math.exp(-0.5), rel=1e-12)
    # three positions, one gt location 1 m from each: DTW = 3, nDTW = exp(-3 / (3 * 1)) = exp(-1)
    assert vlnce_ndtw([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 0, 0]]) == pytest.approx(math.exp(-1), rel=1e-12)


def test_sdtw_is_ndtw_times_success():
    pos = gt = [[0, 0, 0], [0, 0, -1]]                                         # the gt path itself: nDTW = 1
    fail = episode_metrics(pos, [5.0, 4.0], True, 5.0, gt)                     # stopped 4 m away
    ok = episode_metrics(pos, [3.5, 2.5], True, 3.5, gt)
    assert (fail['nDTW'], fail['SDTW']) == (1.0, 0.0) and (ok['nDTW'], ok['SDTW']) == (1.0, 1.0)


# ---------------------------------------------------------------- E-SPA

def test_espa_duration_cost_is_squared_deviation_from_t_over_n():
    from route2step.alignment.espa import dp_segments, dp_backend
    # T = 6, n = 2 (target 3), lambda_dur = 1; frame 4 costs 6 in step 1. b1 = 3: 6 + 0 = 6; b1 = 4: 6 + 1 + 1 = 8;
    # b1 = 5: 0 + 4 + 4 = 8; b1 = 2: 6 + 2 = 8; b1 = 1: 6 + 8 = 14. With |l - target| instead, b1 = 5 would cost 4.
    Lc = np.zeros((6, 2)); Lc[4, 1] = 6.0
    for backend in (None, 'numpy'):                                           # the compiled kernel and the numpy one
        r = dp_segments(Lc, lambda_dur=1.0, backend=backend)
        assert (r.boundaries, r.cost) == ((0, 3, 6), 6.0), (backend or dp_backend(), r)


def test_espa_segments_longer_than_floor_2t_over_n_are_pruned():
    from route2step.alignment.espa import dp_segments
    # T = 7, n = 3: 2T/n = 4.67, so segments of at most 4 frames. Free of the cap, (0, 5, 6, 7) would cost 0;
    # with it the best is (0, 4, 6, 7): frame 4 in step 1 costs 9, everything else 0.
    C = np.full((7, 3), 9.0); C[:5, 0] = 0; C[5, 1] = 0; C[6, 2] = 0
    for backend in (None, 'numpy'):
        r = dp_segments(C, lambda_dur=0.0, backend=backend)
        assert (r.boundaries, r.cost) == ((0, 4, 6, 7), 9.0), r
    # T = 6, n = 3: 2T/n = 4 exactly, and a 4-frame segment is allowed: (0, 4, 5, 6) costs 0
    C = np.full((6, 3), 9.0); C[:4, 0] = 0; C[4, 1] = 0; C[5, 2] = 0
    for backend in (None, 'numpy'):
        assert dp_segments(C, lambda_dur=0.0, backend=backend).boundaries == (0, 4, 5, 6)


def test_espa_semantic_cost_is_neg_log_softmax_of_cosine_over_tau():
    from route2step.alignment.espa import semantic_cost
    # cosines 1 and 0.5 (the frame's norm does not matter); tau = 0.05: logits 20 and 10,
    # costs log(1 + e^-10) and 10 + log(1 + e^-10)
    c = semantic_cost([[2.0, 0.0]], [[1.0, 0.0], [0.5, math.sqrt(3) / 2]], tau=0.05)
    assert c[0, 0] == pytest.approx(math.log1p(math.exp(-10)), rel=1e-9)
    assert c[0, 1] == pytest.approx(10 + math.log1p(math.exp(-10)), rel=1e-12)


def test_espa_action_cost_is_half_squared_distance_to_nearest_intent():
    from route2step.alignment.espa import action_cost
    # vectors: Forward (0, 0, -1), Left (0, 1, 0), Right (0, -1, 0), Stop 0. Step 0 admits Left or Right, step 1 Forward
    # or Stop. Forward vs {Left, Right}: 0.5 * 2 = 1; Left vs Left: 0; Stop vs Left: 0.5 * 1; Left vs {Forward: 2, Stop: 1}: 0.5
    C = action_cost([F, L, R, STOP], [['Left', 'Right'], ['Forward', 'Stop']])
    assert C.tolist() == [[1.0, 0.0], [0.0, 0.5], [0.0, 0.5], [0.5, 0.0]]


def test_espa_objective_weights_semantic_0_4_action_0_6():
    from route2step.alignment.espa import ESPAConfig, align
    # 4 frames (F, F, F, STOP), steps 'Walk.' [Forward] and 'Turn left.' [Left]; frame 0 looks like step 0's text, frames
    # 1-3 like step 1's (orthogonal features, tau = 1: a mismatched frame costs 1 more). No duration term. For the
    # boundary b1 in 1..3: semantic = 4c + (b1 - 1), action = (3 - b1) * 1 + 0.5 (the STOP frame vs Left), c = log(1 + 1/e).
    # 0.4 * sem + 0.6 * act falls with b1 (slope -0.2): b1 = 3. Swapped weights (slope +0.2) would give b1 = 1.
    acts = [F, F, F, STOP]
    P, H = rollout_poses(Pose([0, 0, 0], 0.0), acts)
    tr = Trajectory('w', P, H, acts)
    V = [[1, 0], [0, 1], [0, 1], [0, 1]]; S = [[1, 0], [0, 1]]
    r = align(tr, ['Walk.', 'Turn left.'], [['Forward'], ['Left']], frame_features=V, text_features=S,
              config=ESPAConfig(tau=1.0, lambda_dur=0.0))
    c = math.log1p(math.exp(-1))
    assert r.alignment.boundaries == (0, 3, 4)
    assert r.cost['sem'] == pytest.approx(0.4 * (4 * c + 2), rel=1e-12) and r.cost['act'] == pytest.approx(0.6 * 0.5, rel=1e-12)
    assert r.cost['total'] == pytest.approx(0.4 * (4 * c + 2) + 0.3, rel=1e-12)


def test_espa_stored_cost_under_stair_anchoring_uses_block_targets():
    from route2step.alignment.espa import align
    # 20 frames: 4 left turns, 8 + 4 + 3 forward, STOP; frames 13-16 climb 0.15 m each: the height span (12, 17) anchors
    # the stair step 2. Blocks: frames 0-12 (steps 0, 1: target 6), 12-17 (step 2: 5), 17-20 (step 3: 3). In block 0
    # b1 = 4 costs 0.05 * (4 + 4) = 0.4 (b1 = 5: 0.6 + 0.1; b1 = 3: 0.6 + 0.9). Duration against the block targets:
    # 0.05 * ((4-6)^2 + (8-6)^2 + 0 + 0) = 0.4 (against T/n = 5 it would be 0.05 * (1 + 9 + 0 + 4) = 0.7).
    acts = [L] * 4 + [F] * 15 + [STOP]
    P, H = rollout_poses(Pose([0, 0, 0], 0.0), acts)
    P[:, 1] = np.concatenate([np.zeros(13), 0.15 * np.arange(1, 5), np.full(3, 0.6)])
    tr = Trajectory('w', P, H, acts)
    subs = ['Turn left.', 'Walk down the hall.', 'Go up the stairs.', 'Stop by the door.']
    r = align(tr, subs, [['Left'], ['Forward'], ['Forward'], ['Forward', 'Stop']], stair_steps=[2])
    assert r.anchoring['status'] == 'anchored' and r.anchoring['spans'] == [[12, 17]]
    assert r.alignment.boundaries == (0, 4, 12, 17, 20)
    assert r.cost['dur_targets'] == [6.0, 6.0, 5.0, 3.0]
    assert r.cost['dur'] == pytest.approx(0.4, abs=1e-12) and r.cost['act'] == 0.0 and r.cost['total'] == pytest.approx(0.4, abs=1e-12)


# ---------------------------------------------------------------- corrective rollouts

class _Obs:
    def __init__(self): self.rgb = np.zeros((2, 2, 3), np.uint8)


class GridWorld:
    """No walls, exact arithmetic: the heading is a whole number k of 15-degree turns (TURN_LEFT: k + 1), a forward step
    moves 0.25 m along the facing axis (heading 0: -z, 90: -x, 180: +z, -90: +x; off the axes along `forward_vector`).
    The expert closes the x offset first, then the z offset, turning the shorter way (left at 180 degrees), and says STOP
    within `radius` (planar)."""
    AXES = {0: (0.0, 0.0, -1.0), 6: (-1.0, 0.0, 0.0), 12: (0.0, 0.0, 1.0), 18: (1.0, 0.0, 0.0)}

    def __init__(self): self.pose = Pose([0.0, 0.0, 0.0], 0.0)

    @property
    def pose(self) -> Pose:
        k = self._k if self._k <= 12 else self._k - 24
        return Pose(self._p.copy(), k * math.pi / 12)

    @pose.setter
    def pose(self, p: Pose):
        self._p = np.array(p.position, float)
        self._k = int(round(math.degrees(p.heading) / 15)) % 24

    def reset(self, seed=None, options=None): return _Obs()
    def set_pose(self, p): self.pose = p; return _Obs()
    def close(self): pass

    def step(self, a):
        if a == L: self._k = (self._k + 1) % 24
        elif a == R: self._k = (self._k - 1) % 24
        elif a == F:
            d = self.AXES.get(self._k)
            self._p = self._p + 0.25 * (np.array(d) if d is not None else forward_vector(self.pose.heading))
        return _Obs(), 0.0, a == STOP, False, {}

    def expert_action(self, goal, goal_heading=None, radius=0.25) -> int:
        g = np.asarray(goal.position if isinstance(goal, Pose) else goal, float)
        d = g - self._p
        if math.hypot(d[0], d[2]) <= radius: return STOP
        want = (18 if d[0] > 0 else 6) if abs(d[0]) > 1e-9 else (0 if d[2] < 0 else 12)
        if self._k == want: return F
        return L if (want - self._k) % 24 <= 12 else R


class Plan:
    "A policy that plays `plan`, then `then` for ever (one action per call)."
    def __init__(self, plan, then=F): self.plan, self.then = list(plan), then
    def __call__(self, instruction, state, frames, temperature=0.0, seed=None):
        return [self.plan.pop(0) if self.plan else self.then], '', []


# the segment: 4 m straight ahead along -z from the origin, reference positions every 0.25 m; 16 frames (thresholds 1.0 / 0.5)
WP = Pose([0.0, 0.0, -4.0], 0.0)
REF = [np.array([0.0, 0.0, -0.25 * j]) for j in range(17)]


def _intervene(plan, then=F, **cfg):
    from route2step.navigation.rollouts import Chain, RolloutConfig, intervention
    env = GridWorld()
    start = Pose([0.0, 0.0, 0.0], 0.0)
    chain = Chain(start, env.set_pose(start).rgb)
    return intervention(env, Plan(plan, then), 'i', 'Walk ahead.', chain, WP, REF, 16, RolloutConfig(**cfg))


def test_recovery_thresholds_by_segment_length():
    from route2step.navigation.rollouts import recovery_thresholds
    got = [recovery_thresholds(L_) for L_ in (None, 1, 10, 11, 30, 31, 100)]
    assert got == [(0.5, 0.3), (0.5, 0.3), (0.5, 0.3), (1.0, 0.5), (1.0, 0.5), (2.0, 0.8), (2.0, 0.8)]


def test_takeover_when_deviation_reaches_the_threshold():
    # 6 left turns (facing -x), 4 steps: state 10 is at (-1, 0, 0), d_dev = 1.0 exactly = the threshold: the expert takes
    # over there (states 0-9: d_dev <= 0.75, the policy's); once given back (below) the policy turns to heading 0 and walks
    r = _intervene([L] * 6 + [F] * 4 + [L])
    assert r.triggers == ['deviation'] and r.takeovers == 1
    assert r.poses[10].position.tolist() == [-1.0, 0.0, 0.0]
    assert r.actors[:10] == ['policy'] * 10 and r.actors[10] == 'expert'
    assert r.labels.index(R_) == 10 and r.labels[:10] == [N_] * 10


def test_reconnection_needs_deviation_and_heading_within_15_deg():
    # aside: taken over at (-1, 0, 0) facing -x (state 10). The expert turns 12 times (to +x), walks 4 steps to (0, 0, 0) --
    # passing (-0.5, 0, 0) at d_dev = 0.5 but facing 90 degrees off w_k: no reconnection there -- and turns 6 times to
    # heading 0 (after 5 the error is 15 degrees: within, the threshold inclusive): the policy resumes at state 31, turns
    # the last 15 degrees and walks to w_k.
    r = _intervene([L] * 6 + [F] * 4 + [L])
    assert r.actions[10:31] == [L] * 12 + [F] * 4 + [L] * 5 and r.actors[10:31] == ['expert'] * 21
    assert r.labels[10:31] == [R_] * 21 and r.labels[31] == N_ and r.actors[31] == 'policy'
    assert r.poses[31].position.tolist() == [0.0, 0.0, 0.0] and math.isclose(r.poses[31].heading, -math.radians(15), abs_tol=1e-12)
    assert r.poses[24].position.tolist() == [-0.5, 0.0, 0.0] and r.actors[24] == 'expert'
    assert r.success and r.triggers == ['deviation']
    # back: 12 turns and 4 steps put the agent at (0, 0, 1) facing +z (state 16, d_dev = 1.0: taken over). The expert turns
    # 12 times (state 28: heading 0 but d_dev = 1.0 > 0.5: not yet), walks 2 steps to (0, 0, 0.5): d_dev = 0.5, heading 0:
    # the policy resumes at state 30.
    r = _intervene([L] * 12 + [F] * 4)
    assert r.labels.index(R_) == 16 and r.actions[16:30] == [L] * 12 + [F] * 2 and r.actors[16:30] == ['expert'] * 14
    assert r.labels[16:30] == [R_] * 14 and r.labels[30] == N_ and r.actors[30] == 'policy'
    assert r.poses[30].position.tolist() == [0.0, 0.0, 0.5]
    assert r.success and r.triggers == ['deviation']


def test_only_deviation_takeovers_are_labelled_recovering():
    # the policy stops after 2 steps: the expert walks the remaining 12 steps to (0, 0, -3.5) (0.5 m from w_k: reached),
    # labelled Normal -- a model-stop takeover is not a recovery
    r = _intervene([F, F, STOP])
    assert r.triggers == ['model_stop'] and r.success
    assert r.actors == ['policy'] * 2 + ['expert'] * 12 and r.actions == [F] * 14
    assert set(r.labels) == {N_}
    # the policy's 4 steps run out (turning on the spot): the expert alone walks 14 steps, labelled Normal
    r = _intervene([L, R] * 10, intervention_steps=4)
    assert r.triggers == ['max_steps'] and r.actors == ['policy'] * 4 + ['expert'] * 14 and set(r.labels) == {N_}


def test_segment_lengths_count_frames_between_segment_ends():
    from route2step.navigation.rollouts import segment_lengths
    # segments end at frames 2, 6, 11: L = [2 (from frame 0), 4, 5]
    assert segment_lengths(Alignment(('a', 'b', 'c'), (0, 3, 7, 12))) == [2, 4, 5]
    assert segment_lengths(Alignment(('a',), (0, 1))) == [0]


def test_waypoint_score_is_dist_over_1_5_plus_heading_over_45():
    from route2step.navigation.rollouts import Chain, attempt, waypoint_score
    w = Pose([0.0, 0.0, 0.0], 0.0)
    assert waypoint_score(Pose([0.3, 0, 0], math.radians(9)), w) == pytest.approx(0.3 / 1.5 + 9 / 45, rel=1e-12)    # 0.4
    assert waypoint_score(Pose([0.3, 0, 0], math.radians(90)), w, final=True) == pytest.approx(0.3, rel=1e-12)     # the goal: distance
    # an attempt at w = (0, 0, -2): 6 steps (state 6 at 0.5 m, heading 0: score 1/3), 2 right turns (30 degrees), one step
    # (state 9, 0.31 m away but 30 degrees off: score 0.21 + 0.67 = 0.87). State 6 ends the segment, not the nearest state 9.
    env = GridWorld()
    start = Pose([0.0, 0.0, 0.0], 0.0)
    a = attempt(env, Plan([F] * 6 + [R] * 2 + [F]), 'i', 'Walk ahead.', Chain(start, env.set_pose(start).rgb),
                Pose([0.0, 0.0, -2.0], 0.0), 9)
    assert len(a.actions) == 9 and a.accepted and a.best == 6
    assert np.linalg.norm(a.poses[9].position - [0, 0, -2]) < 0.32


def _hall(n_frames):
    "A straight trajectory of n_frames along -z (0.25 m apart), its episode and the grid world."
    P = line(n_frames)
    tr = Trajectory('h', P, np.zeros(n_frames), [F] * (n_frames - 1) + [STOP])
    ep = Episode('h', 'grid', P[0], (0.0, 0.0, 0.0, 1.0), P[-1], 'Walk ahead. Walk on.', None)
    return tr, ep


def test_attempt_horizon_is_ceil_of_factor_times_segment_length():
    from route2step.navigation.rollouts import RolloutConfig, collect_episode
    # 13 frames, segments (0, 8, 13): ends 7 and 12, L = [7, 5]. horizon_factor 1.5: ceil(10.5) = 11, ceil(7.5) = 8
    # (rounded down: 10, 7). A policy that always walks on uses its whole horizon and is accepted at the waypoint.
    tr, ep = _hall(13)
    al = Alignment(('Walk ahead.', 'Walk on.'), (0, 8, 13))
    rec, _ = collect_episode(GridWorld(), Plan([]), ep, tr, al, RolloutConfig(horizon_factor=1.5))
    log = rec['segment_log']
    assert [s['L'] for s in log] == [7, 5] and [s['horizon'] for s in log] == [11, 8]
    assert [s['attempts'][0]['steps'] for s in log] == [11, 8] and [s['attempts'][0]['best'] for s in log] == [7, 5]
    assert rec['complete']
    rec, _ = collect_episode(GridWorld(), Plan([]), ep, tr, al)                   # the paper's 3 L: 21, 15
    assert [s['horizon'] for s in rec['segment_log']] == [21, 15]


def test_d_a_has_targets_only_on_recovering_states_of_interventions():
    from route2step.navigation.rollouts import corrective_sequences
    from route2step.modules.recurrent import NO_ACTION
    # a hand-written record: segment 0 (states 0-3) accepted from an attempt; segment 1 (states 3-10) an intervention in
    # which the expert acted on states 5 and 6 (Recovering: a right turn, a step)
    tr, ep = _hall(9)
    al = Alignment(('Walk ahead.', 'Walk on.'), (0, 4, 9))
    h15 = math.radians(15)
    rec = {'rollout_id': 'h', 'episode_id': 'h', 'scene_id': 'grid', 'pass': 0, 'complete': True,
           'poses': [[0, 0, -0.25 * j, 0.0] for j in range(5)] + [[0, 0, -1.0, h15], [0, 0, -1.0, 0.0]]
                    + [[0, 0, -1.25 - 0.25 * j, 0.0] for j in range(4)],
           'segments': [0, 0, 0] + [1] * 8,
           'labels': [N_] * 5 + [R_, R_] + [N_] * 4,
           'actions': [F, F, F, F, L, R, F, F, F, F, -1],
           'actors': ['policy'] * 5 + ['expert'] * 2 + ['policy'] * 3 + [''],
           'segment_log': [{'k': 0, 'start': 0, 'end': 3, 'attempts': [{'accepted': True}], 'intervention': None},
                           {'k': 1, 'start': 3, 'end': 10, 'attempts': [{'accepted': False}] * 2,
                            'intervention': {'success': True, 'triggers': ['deviation']}}]}
    sets = corrective_sequences([rec], {'h': ep}, {'h': tr}, {'h': al}, GridWorld())
    da = sets['D_A']
    assert len(da) == 1 and da.texts == ['Walk on.'] and da.n_states == 8                 # states 3-10, segment 1 only
    assert da.execution_states.tolist() == [0, 0, 1, 1, 0, 0, 0, 0]
    assert da.actions.tolist() == [-1, -1, R, F, -1, -1, -1, -1]                          # the expert's two actions only
    assert da.prev_actions.tolist() == [NO_ACTION, F, L, R, F, F, F, F]
    imp = sets['D_A_implicit']
    assert len(imp) == 1 and imp.actions.tolist() == da.actions.tolist() and imp.execution_states.tolist() == [0] * 8


# ---------------------------------------------------------------- reply parsing

def test_released_recovering_prefix_accepts_misspelling_and_fullwidth_colon():
    from route2step.modules.interface import RECOVERING_RE, parse_released_state
    for t in ('Recovering: Go back.', 'Recovring: Go back.', 'recovering：Go back.', '  RECOVRING :  Go back.'):
        s = parse_released_state(f'<answer>{t}</answer>')
        assert (s.state, s.sub_instruction) == (R_, 'Go back.'), t
    assert RECOVERING_RE.match('Recovring：x') and not RECOVERING_RE.match('Recovering the route: go back')
    assert parse_released_state('<answer>Go back.</answer>').state == N_


def test_released_action_digit_4_is_stop():
    from route2step.modules.interface import parse_released_actions
    assert parse_released_actions('4') == [STOP]
    assert parse_released_actions('2, 4, 1') == [L, STOP, F]                    # the released parser reads on after a stop
    assert parse_released_actions('1, 3') == [F, R]
    assert parse_released_actions('4, 2', digits='1234') == [STOP, L]


def test_action_chunk_stops_at_the_first_stop():
    from route2step.modules.interface import parse_action_chunk
    assert parse_action_chunk('Turn right 15 degrees, stop, Move forward 25 cm') == [R, STOP]
    assert parse_action_chunk('stop, Move forward 25 cm, Turn left 15 degrees') == [STOP]
    assert parse_action_chunk('Move forward 25 cm, Move forward 25 cm, Turn left 15 degrees, stop') == [F, F, L]


def test_released_answer_tag_is_read_in_any_case():
    from route2step.modules.interface import released_answer, parse_released_state
    assert released_answer('<think>x</think><Answer> Turn left. </ANSWER>') == 'Turn left.'
    assert released_answer('<ANSWER>Go up the stairs.</answer>') == 'Go up the stairs.'
    assert parse_released_state('<think>[STOP]?</think><ANSWER>Walk on.</ANSWER>').stop is False


def test_parse_state_reads_stop_in_any_case():
    from route2step.modules.interface import InterfaceState, parse_state
    for t in ('[STOP]', '[stop]', '[Stop]', '<answer>[stop]</answer>', '  [sToP] done'):
        assert parse_state(t) == InterfaceState(None, stop=True), t


# ---------------------------------------------------------------- the STOP label of expert sequences

def test_expert_stop_label_within_stop_within_metres_inclusive():
    from route2step.modules.sequences import expert_sequences
    from route2step.modules.recurrent import NO_ACTION, POINTER_STOP
    # frames at x = 0, .25, .25, .25, .5, .75 (actions F, L, L, F, F, STOP): path left .75, .5, .5, .5, .25, 0 m.
    # stop_within = 0.25: frames 4 (exactly 0.25 m left) and 5 are STOP states
    tr = Trajectory('e1', np.array([[0, 0, 0], [.25, 0, 0], [.25, 0, 0], [.25, 0, 0], [.5, 0, 0], [.75, 0, 0]], float),
                    np.array([0, 0, 0.2618, 0.5236, 0.5236, 0.5236]), np.array([F, L, L, F, F, STOP]))
    al = Alignment(('Walk ahead.', 'Turn left twice.', 'Go on.'), (0, 2, 4, 6))
    ep = Episode('e1', 's', np.zeros(3), (0, 0, 0, 1), np.array([0.75, 0, 0]), 'Walk ahead. Turn left twice. Go on.', None)
    S = POINTER_STOP
    mia = expert_sequences('mia', [ep], {'e1': tr}, {'e1': al}, stop_within=0.25)
    assert mia.pointers.tolist() == [0, 0, 1, 1, S, S] and mia.recovering_labels.tolist() == [0, 0, 0, 0, -1, -1]
    uni = expert_sequences('unified', [ep], {'e1': tr}, {'e1': al}, stop_within=0.25)
    assert uni.actions.tolist() == [F, L, L, F, STOP, STOP] and uni.pointers.tolist() == [0, 0, 1, 1, S, S]
    assert uni.prev_actions.tolist() == [NO_ACTION, F, L, L, F, F]
    mag = expert_sequences('mag', [ep], {'e1': tr}, {'e1': al}, stop_within=0.25)
    assert mag.actions.tolist() == [F, L, L, F, STOP, STOP]
    # without stop_within only the STOP frame; 0.2 m: still only it (frame 4 has 0.25 m left)
    for sw in (0.0, 0.2):
        u = expert_sequences('unified', [ep], {'e1': tr}, {'e1': al}, stop_within=sw)
        assert u.actions.tolist() == [F, L, L, F, F, STOP] and u.pointers.tolist() == [0, 0, 1, 1, 2, S]
