"""`RELEASED` against a golden fixture of the official code's own outputs (tests/golden/official_released.json).

The fixture was rendered by `tools/render_official_golden.py`, which runs the official Route2Step evaluation code
(BUAA-GAMMA-LAB/Route2Step at the commit it names) on a fixed set of cases: MIA's, MAG's and the single model's frame
schedules for every history length 1-600, their queries (local: the ms-swift query string; server: the text part
`predict_openai` posts) for fixed instructions, sub-instructions and lengths, and how the official agents read a
fixed list of replies. This test needs neither the official code nor ../shared: it reads the fixture only. Rendering
again from the same commit gives the same bytes, which is how the fixture is checked against the official code.

Regenerate: python tools/render_official_golden.py --official PATH_TO_Route2Step_GIT [--commit SHA]
"""
import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

from route2step.core import STOP
from route2step.modules.interface import (NORMAL, RECOVERING, RELEASED, parse_released_actions, parse_released_state,
                                          query_text, released_answer, released_mag_indices, released_mia_indices,
                                          released_mia_split, serialize_state)
from route2step.modules.models import ServerBackend, uniform_frame_indices

REPO = Path(__file__).resolve().parent.parent
GOLDEN = REPO / 'tests' / 'golden' / 'official_released.json'
PINNED_COMMIT = 'abafa952037ad845d67a37a29911121bef168da4'
FIX = json.loads(GOLDEN.read_text(encoding='utf-8'))
CASES = FIX['cases']
INSTRUCTIONS, REPLIES = CASES['inputs']['instructions'], CASES['inputs']['replies']
SYSTEM = CASES['system_prompts']
MAX_L = 600

# Genuine differences between the official outputs and route2step's, by (group, case id): each test case listed here
# is expected to fail (strict), so that a fix, or a change on either side, shows up.
KNOWN_DIFFERENCES: dict[tuple[str, str], str] = {}      # (group, case id): why route2step differs there; none now


def params(group, cases, key='id'):
    return [pytest.param(c, id=c[key], marks=[pytest.mark.xfail(strict=True, reason=KNOWN_DIFFERENCES[(group, c[key])])]
                         if (group, c[key]) in KNOWN_DIFFERENCES else []) for c in cases]


# --- the fixture itself ------------------------------------------------------------------------------------------

def test_fixture_names_its_source_and_is_self_consistent():
    src = FIX['source']
    assert src['repo'] == 'BUAA-GAMMA-LAB/Route2Step'
    assert src['commit'] == PINNED_COMMIT and re.fullmatch(r'[0-9a-f]{40}', src['commit'])
    assert src['read_from_git_at_commit'] is True
    assert {'agent_dual_qwen2_5_lm.py', 'agent_single_action.py', 'habitat_vln/habitat_eval_qwen2_5_dual_lm.py',
            'habitat_vln/habitat_eval_single_action.py'} <= set(src['files'])
    assert all(re.fullmatch(r'[0-9a-f]{64}', d) for d in src['files'].values())
    assert FIX['generated_by'] == 'tools/render_official_golden.py' and (REPO / FIX['generated_by']).is_file()
    canonical = json.dumps(CASES, ensure_ascii=False, sort_keys=True, separators=(',', ':')).encode()
    assert hashlib.sha256(canonical).hexdigest() == FIX['cases_sha256'], "the cases were edited after rendering"
    sched = CASES['schedules']
    for k in ('mia', 'mia_num_history', 'mag', 'single'):
        assert list(sched[k]) == [str(L) for L in range(1, MAX_L + 1)], k
    assert GOLDEN.stat().st_size < 1_500_000


# --- frame schedules, every history length -----------------------------------------------------------------------

def _mismatches(expected: dict, ours) -> list:
    return [(L, want, got) for L, want in expected.items() if (got := ours(int(L))) != want]


def test_mia_schedule_every_length():
    sched = CASES['schedules']
    assert _mismatches(sched['mia'], released_mia_indices)[:5] == []
    assert _mismatches(sched['mia'], RELEASED.mia_indices)[:5] == []
    assert _mismatches(sched['mia_num_history'], lambda L: len(released_mia_split(L)[0]))[:5] == []
    assert _mismatches({L: v[-min(3, int(L)):] for L, v in sched['mia'].items()}, lambda L: released_mia_split(L)[1])[:5] == []


def test_mag_schedule_every_length():
    sched = CASES['schedules']['mag']
    assert _mismatches(sched, released_mag_indices)[:5] == []
    assert _mismatches(sched, RELEASED.mag_indices)[:5] == []


def test_single_model_schedule_every_length():
    assert _mismatches(CASES['schedules']['single'], uniform_frame_indices)[:5] == []


# --- queries -----------------------------------------------------------------------------------------------------

def _server_text(messages, monkeypatch):
    "(system, text part) of what ServerBackend posts for `messages` (its chat call replaced by a recorder)."
    pytest.importorskip('PIL')
    import route2step.alignment.llm as llm
    sent = []
    monkeypatch.setattr(llm, 'chat_text', lambda ep, msgs, **kw: sent.append(msgs) or 'ok')
    n = sum(c['type'] == 'image' for m in messages if isinstance(m['content'], list) for c in m['content'])
    ServerBackend(endpoint=None).generate(messages, [np.zeros((2, 2, 3), np.uint8)] * n)
    (msgs,) = sent
    assert [m['role'] for m in msgs] == ['system', 'user']
    content = msgs[1]['content']
    assert [c['type'] for c in content] == ['image_url'] * n + ['text']
    return msgs[0]['content'], content[-1]['text']


def _mag_state(case):
    return RELEASED.parse_mia(REPLIES[case['mia_reply']])


@pytest.mark.parametrize('case', params('dual_prompts', CASES['dual_prompts']))
def test_dual_queries(case):
    inst, L = INSTRUCTIONS[case['instruction']], case['L']
    idx = RELEASED.mia_indices(L)
    assert idx == case['mia_frames']
    msgs = RELEASED.mia_messages(inst, len(idx))
    assert msgs[0] == {'role': 'system', 'content': SYSTEM['dual_local']}
    assert query_text(msgs) == case['mia_query']
    state = _mag_state(case)
    assert state.stop == (not case['mag_called'])
    if case['mag_called']:
        idx = RELEASED.mag_indices(L)
        assert idx == case['mag_frames']
        assert serialize_state(state) == case['mag_sub_instruction']
        msgs = RELEASED.mag_messages(inst, state, len(idx))
        assert msgs[0] == {'role': 'system', 'content': SYSTEM['dual_local']}
        assert query_text(msgs) == case['mag_query']


@pytest.mark.parametrize('case', params('dual_server', CASES['dual_prompts']))
def test_dual_server_texts(case, monkeypatch):
    inst, L = INSTRUCTIONS[case['instruction']], case['L']
    assert _server_text(RELEASED.mia_messages(inst, len(RELEASED.mia_indices(L))), monkeypatch) == \
        (SYSTEM['dual_server'], case['mia_server_text'])
    if case['mag_called']:
        msgs = RELEASED.mag_messages(inst, _mag_state(case), len(RELEASED.mag_indices(L)))
        assert _server_text(msgs, monkeypatch) == (SYSTEM['dual_server'], case['mag_server_text'])


@pytest.mark.parametrize('case', params('single_prompts', CASES['single_prompts']))
def test_single_model_queries(case):
    idx = uniform_frame_indices(case['L'])
    assert idx == case['frames']
    msgs = RELEASED.unified_messages(INSTRUCTIONS[case['instruction']], len(idx))
    assert msgs[0] == {'role': 'system', 'content': SYSTEM['single_local']}
    assert query_text(msgs) == case['query']


@pytest.mark.parametrize('case', params('single_server', CASES['single_prompts']))
def test_single_model_server_texts(case, monkeypatch):
    msgs = RELEASED.unified_messages(INSTRUCTIONS[case['instruction']], len(uniform_frame_indices(case['L'])))
    assert _server_text(msgs, monkeypatch) == (SYSTEM['single_server'], case['server_text'])


# --- reading the replies -----------------------------------------------------------------------------------------

@pytest.mark.parametrize('case', params('mia_reply', CASES['parsing'], 'reply'))
def test_mia_reply(case):
    reply = REPLIES[case['reply']]
    assert released_answer(reply) == case['mia_sub_instruction']
    for st in (parse_released_state(reply), RELEASED.parse_mia(reply)):
        assert st.stop == case['mia_stop']
        if not st.stop:
            assert serialize_state(st) == case['mag_sub_instruction']          # what MAG is given
            assert st.state == (RECOVERING if case['mia_recovering'] else NORMAL)
            assert st.sub_instruction == case['mag_sub_instruction_stripped']  # the step without its prefix


@pytest.mark.parametrize('case', params('mag_reply', CASES['parsing'], 'reply'))
def test_mag_reply(case):
    reply = REPLIES[case['reply']]
    assert parse_released_actions(reply) == case['mag_actions']
    assert RELEASED.parse_actions(reply) == case['mag_actions']
    raw = case['mag_actions_parsed']
    assert parse_released_actions(reply, max_actions=len(raw) + 1) == (raw or [STOP])


@pytest.mark.parametrize('case', params('single_reply', CASES['parsing'], 'reply'))
def test_single_model_reply(case):
    reply = REPLIES[case['reply']]
    assert parse_released_actions(reply, 3, '1234') == case['single_actions']
    assert RELEASED.parse_unified(reply) == case['single_actions']
    raw = case['single_actions_parsed']
    assert parse_released_actions(reply, len(raw) + 1, '1234') == (raw or [STOP])


class Says:
    "A backend that answers every query with one fixed text."
    def __init__(self, text): self.text = text
    def generate(self, messages, frames, temperature=0.0, seed=None, **kw): return self.text


@pytest.mark.parametrize('case', params('mia_step', CASES['parsing'], 'reply'))
def test_mia_reply_act_step(case):
    "One act step at the fixture's history length, the reply as MIA's and MAG answering `mag_fixed_reply`: the chunk the official agent queued."
    from route2step.modules.models import MAG, MIA
    from route2step.navigation.agent import Route2StepAgent
    agent = Route2StepAgent(MIA(Says(REPLIES[case['reply']]), RELEASED), MAG(Says(CASES['inputs']['mag_fixed_reply']), RELEASED))
    agent.reset(INSTRUCTIONS['i00_r2r'])
    frame = np.zeros((4, 4, 3), np.uint8)
    agent.frames = [frame] * (CASES['inputs']['parse_length'] - 1)      # the history the official agent had seen
    first = agent.act(frame)
    assert [first] + agent.queue == case['mia_step_actions']
    assert (agent.decisions[-1].state is None) == case["mia_stop"]


def test_released_settings_are_the_official_defaults():
    "Every setting of the official agents that route2step's released protocol hard-wires equals what the official scripts run."
    import inspect
    from route2step.modules.interface import RELEASED_ACTION_KEYS, released_template
    from route2step.navigation.agent import Route2StepAgent
    from route2step.navigation.variants import released_backend
    dual, single = FIX['settings']['dual_r2r'], FIX['settings']['single']
    split = inspect.signature(released_mia_split).parameters
    assert (split['history'].default, split['recent'].default) == (dual['m1_history_frames'], dual['m1_current_frames'])
    assert (RELEASED.mag_window, RELEASED.mag_frames) == (dual['m2_recent_window'], dual['m2_num_frames'])
    assert RELEASED.max_tokens == {'mia': dual['request_config_m1']['max_tokens'], 'mag': dual['request_config_m2']['max_tokens'],
                                   'unified': single['request_config']['max_tokens']}
    temps = {dual['request_config_m1']['temperature'], dual['request_config_m2']['temperature'], single['request_config']['temperature']}
    assert temps == {inspect.signature(Route2StepAgent).parameters['temperature'].default}
    assert inspect.signature(parse_released_actions).parameters['max_actions'].default == dual['action_horizon'] == single['action_horizon']
    assert dict(RELEASED_ACTION_KEYS) == dual['action_mapping']
    assert RELEASED.mia_resegmentation is dual['enable_m1_recursive_split']
    assert released_template(True).mia_resegmentation is RESEG['settings']['enable_m1_recursive_split']
    assert RELEASED.single_model_jpeg_quality == single['jpeg_quality']
    for module, served in (('mia', dual['m1_server_model']), ('mag', dual['m2_server_model'])):
        b = released_backend(module, '/nonexistent', url='http://127.0.0.1:9/v1')
        assert (b.q, b.endpoint.model) == (dual['jpeg_quality'], served)
    # the official agent stops on MIA's stop and hands MAG the answer as written: route2step's only released behaviour
    assert (dual['stop_on_m1_stop_token'], dual['strip_m1_recovering_prefix_for_m2'], dual['enable_m2_recover_limit']) == (True, False, False)


# --- the official RxR evaluation's MIA re-segmentation (--enable_m1_recursive_split) -------------------------------

RESEG = CASES['mia_resegmentation']


def test_resegmentation_schedule_every_length():
    "With re-segmentation on, every MIA call's frames, for every history length 1-600, are the official RxR agent's."
    from route2step.modules.interface import released_resegmentation_split, released_template
    assert RESEG['settings']['enable_m1_recursive_split'] is True and RESEG['settings']['history_buffer_size'] == 100
    assert len(RESEG['mia']) == 600
    assert _mismatches(RESEG['mia'], released_template(True).mia_indices)[:5] == []
    assert _mismatches(RESEG['mia_num_history'], lambda L: len(released_resegmentation_split(L)[0]))[:5] == []


@pytest.mark.parametrize('case', RESEG['decisions'], ids=[c['reply'] for c in RESEG['decisions']])
def test_resegmentation_decision(case):
    "MIA's first reply, then (when the official agent asks again) its second: the calls, the query and what MAG is given."
    from route2step.modules.interface import query_text, released_template
    from route2step.modules.models import MIA
    sent = []
    class Scripted:
        def generate(self, messages, frames, temperature=0.0, seed=None, **kw):
            sent.append((messages, len(frames)))
            return REPLIES[case['reply']] if len(sent) == 1 else RESEG['second_mia_reply']
    L = RESEG['length']
    out = MIA(Scripted(), released_template(True))(INSTRUCTIONS['i00_r2r'], [np.zeros((4, 4, 3), np.uint8)] * L)
    assert len(sent) == case['mia_calls'] and out.frames_used == RESEG['mia'][str(L)]
    assert out.state.stop == (not case['mag_called'])
    if case['mag_called']: assert serialize_state(out.state) == case['mag_sub_instruction']
    if case['mia_calls'] == 2:
        assert query_text(sent[1][0]) == case['second_mia_query'] and sent[1][1] == len(out.frames_used)
        assert out.first_raw == REPLIES[case['reply']]
