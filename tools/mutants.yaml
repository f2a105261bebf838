# Hand-made faults in the scoring and labelling code, for `make mutation` (tools/mutation_check.py).
#
# Each mutant breaks one rule, stated in `rule`. `old` occurs exactly once in the code cells of `notebook` and exactly
# once in `module` (the file `notebook` exports); the check replaces it by `new` in both, in a copy of the repository,
# and runs `tests` there (pytest node ids / files under tests/, or notebooks for nbdev_test), in order, until one
# fails. A mutant that no test kills is a rule that no test holds. Keep each one small and plausible (an off-by-one,
# < for <=, a wrong constant, a swapped argument, a dropped term), importable, and a real change of behaviour.

# ---- VLN-CE metrics (nbs/00_core.ipynb: the success rule; nbs/02_metrics.ipynb: the episode metrics) ----
- id: success_strictly_within_3m
  rule: "success is STOP called strictly closer than 3 m to the goal (exactly 3.0 m is a failure, as habitat-lab)"
  notebook: nbs/00_core.ipynb
  module: route2step/core.py
  old: "return bool(called_stop) and float(distance_to_goal) < radius"
  new: "return bool(called_stop) and float(distance_to_goal) <= radius"
  tests: [tests/test_scoring_rules.py::test_success_needs_distance_strictly_below_3m, nbs/00_core.ipynb, nbs/02_metrics.ipynb]

- id: success_needs_stop
  rule: "success needs the agent to have called STOP (stopping near the goal by running out of steps is a failure)"
  notebook: nbs/00_core.ipynb
  module: route2step/core.py
  old: "return bool(called_stop) and float(distance_to_goal) < radius"
  new: "return float(distance_to_goal) < radius"
  tests: [tests/test_scoring_rules.py::test_success_needs_the_agent_to_call_stop, nbs/00_core.ipynb, nbs/02_metrics.ipynb]

- id: oracle_success_strictly_within_3m
  rule: "oracle success (OS) is some visited position strictly closer than 3 m to the goal (exactly 3.0 m does not count)"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "'OS': float(np.any(d < success_distance))"
  new: "'OS': float(np.any(d <= success_distance))"
  tests: [tests/test_scoring_rules.py::test_oracle_success_needs_some_position_strictly_below_3m, nbs/02_metrics.ipynb]

- id: navigation_error_is_final_distance
  rule: "navigation error (NE) is the geodesic distance to the goal at the final position, not the closest one"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "ne = float(d[-1])"
  new: "ne = float(d.min())"
  tests: [tests/test_scoring_rules.py::test_navigation_error_is_the_final_distance_not_the_closest, nbs/02_metrics.ipynb]

- id: spl_capped_by_max_of_path_and_geodesic
  rule: "SPL = S * l / max(p, l): a success on a path shorter than the start-goal geodesic scores 1, never more"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "spl = (l / max(p, l) if max(p, l) > 0 else 1.0) if success else 0.0"
  new: "spl = (l / p if p > 0 else 1.0) if success else 0.0"
  tests: [tests/test_scoring_rules.py::test_spl_divides_by_max_of_path_length_and_geodesic, nbs/02_metrics.ipynb]

- id: spl_zero_on_failure
  rule: "SPL is 0 for an episode that does not succeed, however efficient its path"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "spl = (l / max(p, l) if max(p, l) > 0 else 1.0) if success else 0.0"
  new: "spl = (l / max(p, l) if max(p, l) > 0 else 1.0)"
  tests: [tests/test_scoring_rules.py::test_spl_is_zero_when_the_episode_fails, nbs/02_metrics.ipynb]

- id: path_length_is_3d
  rule: "path length sums the 3-D distance between consecutive positions (climbing counts)"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))"
  new: "return float(np.sum(np.linalg.norm(np.diff(p[:, [0, 2]], axis=0), axis=1)))"
  tests: [tests/test_scoring_rules.py::test_path_length_sums_3d_steps_including_height, nbs/02_metrics.ipynb]

- id: ndtw_drops_repeated_positions
  rule: "VLN-CE nDTW drops consecutive repeated positions (turning in place) before DTW"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "q = drop_repeats(positions); g = _points(gt_locations, 'gt_locations')"
  new: "q = _points(positions); g = _points(gt_locations, 'gt_locations')"
  tests: [tests/test_scoring_rules.py::test_ndtw_drops_repeated_positions_before_dtw, nbs/02_metrics.ipynb]

- id: ndtw_normalised_by_reference_length
  rule: "nDTW = exp(-DTW / (3 m * |reference|)): normalised by the number of gt locations, not of the agent's positions"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "return float(math.exp(-d / (threshold * len(g))))"
  new: "return float(math.exp(-d / (threshold * len(q))))"
  tests: [tests/test_scoring_rules.py::test_ndtw_is_normalised_by_the_reference_length, nbs/02_metrics.ipynb]

- id: sdtw_gated_by_success
  rule: "SDTW = nDTW * success: a failed episode has SDTW 0"
  notebook: nbs/02_metrics.ipynb
  module: route2step/metrics.py
  old: "'SDTW': nd * success}"
  new: "'SDTW': nd}"
  tests: [tests/test_scoring_rules.py::test_sdtw_is_ndtw_times_success, nbs/02_metrics.ipynb]

# ---- E-SPA: costs and the dynamic program (nbs/23_espa.ipynb) ----
- id: espa_duration_cost_squared
  rule: "E-SPA's duration cost is lambda_dur * (segment length - T/n)^2 (squared, in the compiled DP kernel)"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "dur[l] = lam_dur * (l - target) * (l - target)"
  new: "dur[l] = lam_dur * abs(l - target)"
  tests: [tests/test_scoring_rules.py::test_espa_duration_cost_is_squared_deviation_from_t_over_n, tests/test_espa.py::test_fast_dp_equals_reference, nbs/23_espa.ipynb]

- id: espa_segments_capped_at_2t_over_n
  rule: "E-SPA prunes candidate segments longer than floor(2T/n) frames (a segment of 2T/n rounded up is not allowed)"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "lmax = max(1, int(math.floor(max_len_factor * T / n + 1e-9))) if lmax is None else int(lmax)"
  new: "lmax = max(1, int(math.ceil(max_len_factor * T / n - 1e-9))) if lmax is None else int(lmax)"
  tests: [tests/test_scoring_rules.py::test_espa_segments_longer_than_floor_2t_over_n_are_pruned, tests/test_espa.py::test_fast_dp_equals_reference, nbs/23_espa.ipynb]

- id: espa_semantic_cost_divides_by_tau
  rule: "E-SPA's semantic cost is -log softmax over the steps of cosine similarity / tau (tau = 0.05 sharpens it)"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "z = Vn @ Sn.T / tau"
  new: "z = Vn @ Sn.T * tau"
  tests: [tests/test_scoring_rules.py::test_espa_semantic_cost_is_neg_log_softmax_of_cosine_over_tau, nbs/23_espa.ipynb]

- id: espa_action_cost_nearest_intent
  rule: "E-SPA's action cost is half the squared distance to the NEAREST admissible intent of the step"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "out[:, k] = 0.5 * np.min(((M[:, None, :] - Y[None]) ** 2).sum(-1), axis=1)"
  new: "out[:, k] = 0.5 * np.max(((M[:, None, :] - Y[None]) ** 2).sum(-1), axis=1)"
  tests: [tests/test_scoring_rules.py::test_espa_action_cost_is_half_squared_distance_to_nearest_intent, nbs/23_espa.ipynb]

- id: espa_weights_not_swapped
  rule: "E-SPA's frame cost is lambda_sem * c_sem + lambda_act * c_act (0.4 semantic, 0.6 action; not swapped)"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "L = config.lambda_act * c_act + (config.lambda_sem * c_sem if c_sem is not None else 0.0)"
  new: "L = config.lambda_sem * c_act + (config.lambda_act * c_sem if c_sem is not None else 0.0)"
  tests: [tests/test_scoring_rules.py::test_espa_objective_weights_semantic_0_4_action_0_6, nbs/23_espa.ipynb]

- id: espa_stored_cost_uses_block_targets
  rule: "under stair anchoring E-SPA's stored cost uses each block's duration target (frames/steps), the one its DP minimised"
  notebook: nbs/23_espa.ipynb
  module: route2step/alignment/espa.py
  old: "cost_terms(b, c_sem, c_act, config, blocks), anch, config)"
  new: "cost_terms(b, c_sem, c_act, config), anch, config)"
  tests: [tests/test_scoring_rules.py::test_espa_stored_cost_under_stair_anchoring_uses_block_targets, nbs/23_espa.ipynb]

# ---- corrective rollouts: takeover, reconnection and labels (nbs/42_rollouts.ipynb) ----
- id: rollout_thresholds_short_segment_inclusive
  rule: "takeover/reconnection thresholds are 0.5/0.3 m for an expert segment of <= 10 frames (10 included)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "if L is None or L <= 10: return 0.5, 0.3"
  new: "if L is None or L < 10: return 0.5, 0.3"
  tests: [tests/test_scoring_rules.py::test_recovery_thresholds_by_segment_length, nbs/42_rollouts.ipynb]

- id: rollout_takeover_at_threshold
  rule: "the expert takes over once the deviation d_dev reaches the takeover threshold (d_dev >= threshold)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "if not expert and dev >= takeover:"
  new: "if not expert and dev > takeover:"
  tests: [tests/test_scoring_rules.py::test_takeover_when_deviation_reaches_the_threshold, nbs/42_rollouts.ipynb]

- id: rollout_reconnect_needs_heading
  rule: "the policy resumes (reconnection) only when d_dev <= the reconnection threshold AND the heading is within 15 deg of w_k"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "and heading_error_deg(pose, waypoint) <= RECONNECT_ANGLE_DEG:"
  new: "and True:"
  tests: [tests/test_scoring_rules.py::test_reconnection_needs_deviation_and_heading_within_15_deg, nbs/42_rollouts.ipynb]

- id: rollout_reconnect_threshold
  rule: "reconnection uses the reconnection threshold (0.5 m for 11-30 frames), not the takeover one"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "actors and actors[-1] == 'expert' and dev <= reconnect"
  new: "actors and actors[-1] == 'expert' and dev <= takeover"
  tests: [tests/test_scoring_rules.py::test_reconnection_needs_deviation_and_heading_within_15_deg, nbs/42_rollouts.ipynb]

- id: rollout_recovering_only_after_deviation
  rule: "only the expert's steps after a DEVIATION takeover are labelled Recovering (model-stop, near-goal, max-steps takeovers stay Normal)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "labels.append(RECOVERING if by == 'expert' and trigger == 'deviation' else NORMAL)"
  new: "labels.append(RECOVERING if by == 'expert' else NORMAL)"
  tests: [tests/test_scoring_rules.py::test_only_deviation_takeovers_are_labelled_recovering, nbs/42_rollouts.ipynb]

- id: rollout_segment_lengths_from_frame_0
  rule: "L_k counts the frames between consecutive segment ends, the first from frame 0 (route_rewrite.py)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "return [ends[0]] + [ends[k] - ends[k - 1] for k in range(1, al.n)]"
  new: "return [ends[0] + 1] + [ends[k] - ends[k - 1] for k in range(1, al.n)]"
  tests: [tests/test_scoring_rules.py::test_segment_lengths_count_frames_between_segment_ends, nbs/42_rollouts.ipynb]

- id: rollout_waypoint_score_has_heading_term
  rule: "an attempt's best reaching state minimises dist/1.5 m + heading error/45 deg (the heading term counts)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "return d if final else d / WAYPOINT_RADIUS_M + heading_error_deg(pose, waypoint) / WAYPOINT_ANGLE_DEG"
  new: "return d if final else d / WAYPOINT_RADIUS_M"
  tests: [tests/test_scoring_rules.py::test_waypoint_score_is_dist_over_1_5_plus_heading_over_45, nbs/42_rollouts.ipynb]

- id: rollout_horizon_is_ceil
  rule: "an attempt's horizon is ceil(horizon_factor * L_k) actions (rounded up, not down)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "horizon = max(1, int(math.ceil(config.horizon_factor * lengths[k])))"
  new: "horizon = max(1, int(config.horizon_factor * lengths[k]))"
  tests: [tests/test_scoring_rules.py::test_attempt_horizon_is_ceil_of_factor_times_segment_length, nbs/42_rollouts.ipynb]

- id: d_a_targets_only_recovering_states
  rule: "D_A supervises only the Recovering states of an intervention segment (other states get no target)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "tgt = np.where(r & (acts[a0:a1] >= 0), acts[a0:a1], -1)"
  new: "tgt = np.where(acts[a0:a1] >= 0, acts[a0:a1], -1)"
  tests: [tests/test_scoring_rules.py::test_d_a_has_targets_only_on_recovering_states_of_interventions, nbs/42_rollouts.ipynb]

- id: d_a_only_intervention_segments
  rule: "D_A holds sequences only of segments that needed an intervention rollout (accepted attempts give none)"
  notebook: nbs/42_rollouts.ipynb
  module: route2step/navigation/rollouts.py
  old: "if s['intervention'] is None: continue"
  new: "if s['intervention'] is None: pass"
  tests: [tests/test_scoring_rules.py::test_d_a_has_targets_only_on_recovering_states_of_interventions, nbs/42_rollouts.ipynb]

# ---- reply parsing (nbs/30_interface.ipynb) ----
- id: recovering_re_misspelling
  rule: "MIA's 'Recovering:' prefix is read as the released code's regex: the misspelling 'Recovring' and a full-width colon count"
  notebook: nbs/30_interface.ipynb
  module: route2step/modules/interface.py
  old: "RECOVERING_RE = re.compile(r'^\\s*(?:Recovering|Recovring)\\s*[:：]\\s*', re.I)"
  new: "RECOVERING_RE = re.compile(r'^\\s*(?:Recovering)\\s*[:：]\\s*', re.I)"
  tests: [tests/test_scoring_rules.py::test_released_recovering_prefix_accepts_misspelling_and_fullwidth_colon, nbs/30_interface.ipynb]

- id: released_digit_4_is_stop
  rule: "in the released action reply the digit 4 means stop (actions 1-3 are forward, left, right)"
  notebook: nbs/30_interface.ipynb
  module: route2step/modules/interface.py
  old: "a = STOP if m.group(1) == '4' else int(m.group(1))"
  new: "a = int(m.group(1))"
  tests: [tests/test_scoring_rules.py::test_released_action_digit_4_is_stop, nbs/30_interface.ipynb]

- id: action_chunk_nothing_after_stop
  rule: "an action chunk ends at its first stop: nothing after a stop is executed"
  notebook: nbs/30_interface.ipynb
  module: route2step/modules/interface.py
  old: "if a == STOP or len(out) == max_actions: break"
  new: "if len(out) == max_actions: break"
  tests: [tests/test_scoring_rules.py::test_action_chunk_stops_at_the_first_stop, nbs/30_interface.ipynb]

- id: released_answer_tag_any_case
  rule: "the released agent reads MIA's <answer>...</answer> tag in any letter case"
  notebook: nbs/30_interface.ipynb
  module: route2step/modules/interface.py
  old: "m = re.search(r'<answer>(.*?)</answer>', t, flags=re.S | re.I)"
  new: "m = re.search(r'<answer>(.*?)</answer>', t, flags=re.S)"
  tests: [tests/test_scoring_rules.py::test_released_answer_tag_is_read_in_any_case, nbs/30_interface.ipynb]

- id: parse_state_stop_any_case
  rule: "MIA's reply '[STOP]' stops in any letter case ('[stop]', '[Stop]')"
  notebook: nbs/30_interface.ipynb
  module: route2step/modules/interface.py
  old: "if t.upper().startswith(STOP_TOKEN): return InterfaceState(None, NORMAL, True)"
  new: "if t.startswith(STOP_TOKEN): return InterfaceState(None, NORMAL, True)"
  tests: [tests/test_scoring_rules.py::test_parse_state_reads_stop_in_any_case, nbs/30_interface.ipynb]

# ---- the STOP label of expert sequences (nbs/35_sequences.ipynb) ----
- id: expert_stop_within_inclusive
  rule: "with stop_within, every expert state whose remaining path is <= stop_within metres is labelled STOP (inclusive)"
  notebook: nbs/35_sequences.ipynb
  module: route2step/modules/sequences.py
  old: "((path_left(tr) <= stop_within + 1e-6) if stop_within > 0 else False)"
  new: "((path_left(tr) < stop_within) if stop_within > 0 else False)"
  tests: [tests/test_scoring_rules.py::test_expert_stop_label_within_stop_within_metres_inclusive, nbs/35_sequences.ipynb]

- id: expert_unified_target_stop
  rule: "the unified model's expert target is STOP at every state labelled STOP (within stop_within of the goal), not the action taken"
  notebook: nbs/35_sequences.ipynb
  module: route2step/modules/sequences.py
  old: "'actions': np.where(done, STOP, A)}"
  new: "'actions': A}"
  tests: [tests/test_scoring_rules.py::test_expert_stop_label_within_stop_within_metres_inclusive, nbs/35_sequences.ipynb]
