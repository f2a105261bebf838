#!/usr/bin/env python
"""Render `tests/golden/official_released.json`: what the official Route2Step evaluation code (BUAA-GAMMA-LAB/Route2Step,
read at a pinned commit) gives for a fixed, deterministic set of cases: the frame schedules of MIA, MAG and the
single model for every history length 1-600, the MIA / MAG / single-model queries for a fixed list of instructions,
sub-instructions and history lengths, and how the agents read a fixed list of replies.

Nothing of the official code is copied into this repository: the official files are extracted at the commit into a
temporary folder and imported from there, with the heavy modules they import at top level (torch, cv2, habitat,
PIL, swift, httpx) replaced by stubs in `sys.modules`; numpy is the real one (the schedules use `np.linspace` and
`np.round`). Every output is produced by calling the official code itself:

* the agents are configured by their own `__init__` (run under the stubs, fed the arguments the official eval
  scripts `habitat_vln/habitat_eval_*.py` pass by default, read from their argparse definitions with `ast`); each
  case then gets a fresh instance made with `object.__new__`, given only the attributes the called methods read
  (copied from that configured agent), and fresh history state;
* schedules: `DualReason_Agent.get_images_for_modules(mode='module1'|'module2')` and
  `SingleActionAgent.select_global_history_images` (`global_uniform_indices`) on a history of L frames;
* queries: one step of `DualReason_Agent.act` / `SingleActionAgent.act` with stub engines that record the request
  (`predict_swift` / `_predict_local`, i.e. `_build_m1_prompt`, `build_m2_prompt`, `build_action_prompt`) and return
  scripted replies; the server-mode text is what `predict_openai` / `_predict_server` post;
* replies: `_extract_m1_sub_instruction`, `M1_RECOVERING_PREFIX_RE`, `_format_m2_sub_instruction`,
  `parse_action_string` (both agents), and `act` for what the agent then does (stop or not, the text MAG gets, the
  action chunk after `action_horizon` and the empty-reply fallback).

Usage: python tools/render_official_golden.py --official /path/to/Route2Step[.git] [--commit SHA] [--out FILE]
"""
from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import hashlib
import importlib.util
import io
import json
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import types
from pathlib import Path
from types import SimpleNamespace
from unittest import mock

import numpy

REPO_NAME = 'BUAA-GAMMA-LAB/Route2Step'
PINNED_COMMIT = 'abafa952037ad845d67a37a29911121bef168da4'
ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / 'tests' / 'golden' / 'official_released.json'
DUAL, SINGLE = 'agent_dual_qwen2_5_lm.py', 'agent_single_action.py'
DUAL_EVAL, SINGLE_EVAL = 'habitat_vln/habitat_eval_qwen2_5_dual_lm.py', 'habitat_vln/habitat_eval_single_action.py'
R2R_SH, RXR_SH = 'scripts/eval_qwen2_5_dual_lm.sh', 'scripts/eval_qwen2_5_dual_rxr.sh'
FILES = (DUAL, SINGLE, DUAL_EVAL, SINGLE_EVAL, R2R_SH, RXR_SH)

# ---------------------------------------------------------------------------------------------------------------
# The fixed cases (inputs only; every output comes from the official code)

MAX_L = 600                                   # schedules for every history length 1..MAX_L
DUAL_PROMPT_LENGTHS = (1, 2, 3, 4, 5, 6, 18, 19, 41, 500)
SINGLE_PROMPT_LENGTHS = (1, 2, 3, 7, 8, 9, 10, 17, 100, 500)
PARSE_LENGTH = 12                             # the history length of the `act` steps that read the replies
M1_FIXED = '<answer>Walk forward to the door</answer>'       # MIA's reply when a step is about MAG's reply
MAG_FIXED = 'Move forward 25 cm, Turn left 15 degrees'         # MAG's reply when a step is about MIA's reply
RESEG_SECOND = '<answer>Walk to the door</answer>'             # MIA's reply to the re-segmentation query

_LONG = ' '.join(f"Step {k}: walk past the {obj} and turn {'left' if k % 2 else 'right'} at the {room}, then "
                 f"continue {k * 3} steps until you see the {obj2}."
                 for k, (obj, room, obj2) in enumerate(
                     [('sofa', 'kitchen', 'fridge'), ('table', 'hallway', 'stairs'), ('bed', 'bathroom', 'mirror'),
                      ('plant', 'landing', 'railing'), ('piano', 'lounge', 'fireplace'), ('desk', 'office', 'window')]
                     * 5, 1))

INSTRUCTIONS = {
    'i00_r2r': 'Walk out of the bedroom and turn left. Walk down the hallway and stop at the top of the stairs.',
    'i01_padded_newline': '  Go up the stairs.\nThen turn right into the kitchen and wait by the fridge.  ',
    'i02_unicode': 'Gehen Sie geradeaus – dann links ins Café; 向前走到厨房，然后停下。 Ça va? 🚪➡️',
    'i03_empty': '',
    'i04_whitespace_only': ' \t\n',
    'i05_one_char': 'x',
    'i06_very_long': _LONG,
    'i07_recovering_prefix': 'Recovering: go back to the door you came through and then exit the room.',
    'i08_stop_token': 'Stop here. [STOP] Then continue to the sofa.',
    'i09_format_chars': 'Use {instruction} and {interface}, 100% literally: %s {0} {{}} \\n "quoted" \'single\'',
    'i10_tags': 'Look at the <image> on the wall, then go through the <answer>door</answer>.',
    'i11_hindi_telugu': 'आगे बढ़ें और बाएं मुड़ें। ముందుకు వెళ్ళండి మరియు ఆగండి.',
    'i12_crlf_tab_nbsp_zwsp': 'Turn left.\r\nWalk forward.\tStop at the plant.\u00a0\u200b',
}

# MIA replies (also the sub-instructions MAG gets in the dual prompt cases)
SUB_REPLIES = {
    'm00_think_answer': '<think> Current Instruction: Walk out of the bedroom | Status: Completed | Next Instruction: '
                        'Turn left </think>\n<answer> Turn left and walk down the hallway. </answer>',
    'm01_recovering': '<think> Current Instruction: Walk down the hallway | Status: Executing | Next Instruction: None '
                      '</think>\n<answer>Recovering: Turn around and walk back to the hallway.</answer>',
    'm02_recovering_fullwidth_colon': '<answer>Recovering：walk to the stairs</answer>',
    'm03_recovring_misspelt_untagged': '  recovring :  go back to the kitchen  ',
    'm04_stop': '<answer>[STOP]</answer>',
    'm05_stop_lowercase': '<think>Status: Completed | Next Instruction: None</think><answer>[stop]</answer>',
    'm06_empty': '',
    'm07_lead_next_instruction': 'Next Instruction to Execute: Walk into the kitchen and stop by the fridge.',
    'm08_unterminated_think': '<think>unterminated reasoning about the sofa',
    'm09_unicode_answer': '<answer>向前走到厨房，然后停下。</answer>',
    'm10_uppercase_tags_multiline': '<ANSWER>\nGo up the stairs\nand wait at the top\n</ANSWER>',
    'm11_long_answer': '<answer>Walk forward along the long corridor past the paintings until the end</answer>',
    'm12_short_answer': '<answer>Turn left at the door</answer>',
    'm13_recovering_prefix_only': '<answer>Recovering:</answer>',
    'm14_recovering_stop': '<answer>Recovering: [STOP]</answer>',
    'm15_double_lead': 'Instruction: Analyze: walk to the chair',
}

OTHER_REPLIES = {
    'r00_three_actions': 'Move forward 25 cm, Turn left 15 degrees, Turn right 15 degrees',
    'r01_four_forward': 'Move forward 25 cm, Move forward 25 cm, Move forward 25 cm, Move forward 25 cm',
    'r02_stop': 'stop',
    'r03_stop_capital_period': 'Stop.',
    'r04_digits': '1, 2, 3',
    'r05_digit_4': '4',
    'r06_digits_0_1': '0, 1',
    'r07_digits_one_piece': '1 2 3',
    'r08_digits_out_of_range': '5, 6, 7',
    'r09_fullwidth_commas': 'Move forward 25 cm，Turn left 15 degrees，stop',
    'r10_newlines': 'Move forward 25 cm\nTurn right 15 degrees\n\nstop\n',
    'r11_uppercase': 'MOVE FORWARD 25 CM, TURN LEFT 15 DEGREES',
    'r12_wrong_amounts': 'move forward 50 cm, turn left 30 degrees',
    'r13_stop_in_middle': 'Move forward 25 cm, stop, Turn left 15 degrees',
    'r14_numbered_words': 'Action 1: Move forward 25 cm, Step 2) turn right',
    'r15_menu_echo': '1) Move forward 25 cm, 2) Turn left 15 degrees, 3) Turn right 15 degrees, 4) stop.',
    'r16_stop_substrings': 'stopwatch, nonstop',
    'r17_turn_and_stop': 'Turn left 15 degrees and stop',
    'r18_stop_and_forward': 'stop and move forward 25 cm',
    'r19_answer_tagged_action': '<answer>Move forward 25 cm</answer>',
    'r20_only_separators': ',,,\n ,',
    'r21_fullwidth_digits': '３, ４',
    'r22_decimals': '2.5, 3.0',
    'r23_action_then_digit': 'Turn left 15 degrees, 3',
    'r24_digit_0': '0',
    'r25_unicode_case': 'İstanbul 1, ŞTOP 2',
    'r26_four_with_stop': 'Move forward 25 cm, Turn left 15 degrees, Turn right 15 degrees, stop',
    'r27_semicolons': 'Move forward 25 cm; Turn left 15 degrees; Turn right 15 degrees',
    'r28_whitespace_only': '  \n\t ',
    'r29_prose_digits': 'The answer is 3 then 4',
    'r30_reseg_30_chars': '<answer>Walk to the red door, then wait by it.</answer>',
    'r31_reseg_31_chars': '<answer>Walk to the red door, then wait by it!!</answer>',
    'r32_very_long': ', '.join(['Move forward 25 cm'] * 40),
}
REPLIES = {**SUB_REPLIES, **OTHER_REPLIES}

# What the official shell scripts pass on top of the argparse defaults (see scripts/eval_qwen2_5_dual_*.sh): the
# R2R script sets the vLLM HTTP timeout and retries (transport only) and no recover limit; the RxR script adds
# `--enable_m1_recursive_split` (and `--rxr_language en`, a dataset filter).
R2R_OVERRIDES = {'http_timeout_s': 0.0, 'http_retry_count': -1}
RXR_OVERRIDES = {'enable_m1_recursive_split': True, 'rxr_language': 'en'}

# The attributes the called methods (act, get_images_for_modules, the prompt builders, predict_swift, predict_openai,
# parse_action_string, _format_m2_sub_instruction, _apply_m2_recover_limit) read, copied from the configured agent.
DUAL_READS = ('require_map', 'image_size', 'history_buffer_size', 'use_single_model', 'action_horizon',
              'm1_history_frames', 'm1_current_frames', 'm1_history_window', 'm1_turn_aware_sampling',
              'm1_turn_frame_budget', 'enable_m1_recursive_split', 'm2_recent_window', 'm2_num_frames',
              'stop_on_m1_stop_token', 'enable_align_turn_rule', 'filter_align_memory_for_m2',
              'strip_m1_recovering_prefix_for_m2', 'enable_m2_recover_limit', 'm2_recover_max_consecutive',
              'm2_recover_cooldown', 'm1_server_url', 'm1_server_model', 'm2_server_url', 'm2_server_model',
              'request_config_m1', 'request_config_m2', 'action_mapping', 'jpeg_quality',
              'enable_image_data_url_cache', 'image_data_url_cache_size', 'http_retry_count', 'http_retry_backoff_s',
              'http_retry_max_backoff_s',
              # per-episode state, as `__init__` leaves it
              'rgb_history', 'rgb_pil_history', 'rgb_uid_history', '_next_frame_uid', '_action_to_frame_uid',
              'topdown_map_list', 'pending_action_list', 'episode_id', 'last_reasoning', 'last_action_str',
              'current_m1_answer', 'current_m2_sub_instruction', 'just_predicted', 'align_phase_active',
              'm2_history_start_uid', 'm2_recover_consecutive', 'm2_recover_cooldown_remaining',
              '_image_data_url_cache', '_http_clients')
SINGLE_READS = ('image_size', 'action_horizon', 'jpeg_quality', 'server_url', 'server_model', 'request_config',
                'image_data_url_cache_size', 'rgb_history', 'pending_action_list', 'last_action_str', 'last_prompt',
                'last_frame_indices', 'just_predicted', '_image_data_url_cache')


# ---------------------------------------------------------------------------------------------------------------
# Extraction and stubs

def sha256(b: bytes) -> str: return hashlib.sha256(b).hexdigest()


def extract(official: Path, commit: str, dest: Path) -> tuple[str, bool, dict]:
    "Write FILES at `commit` under `dest`: (full commit, whether it was read from git at that commit, {path: sha256})."
    is_git = (official / '.git').exists() or ((official / 'HEAD').is_file() and (official / 'objects').is_dir())
    digests = {}
    if is_git:
        git = ['git', '--git-dir', str(official / '.git') if (official / '.git').exists() else str(official)]
        full = subprocess.run(git + ['rev-parse', '--verify', f'{commit}^{{commit}}'], check=True, capture_output=True,
                              text=True).stdout.strip()
        for f in FILES:
            data = subprocess.run(git + ['show', f'{full}:{f}'], check=True, capture_output=True).stdout
            (dest / f).parent.mkdir(parents=True, exist_ok=True); (dest / f).write_bytes(data); digests[f] = sha256(data)
        return full, True, digests
    print(f"warning: {official} is not a git repository; its files are taken as they are and recorded under the "
          f"commit given ({commit}), unverified", file=sys.stderr)
    for f in FILES:
        (dest / f).parent.mkdir(parents=True, exist_ok=True); shutil.copyfile(official / f, dest / f)
        digests[f] = sha256((dest / f).read_bytes())
    return commit, False, digests


class _Record:
    "Stand-in for swift's InferRequest / RequestConfig: keeps its arguments."
    def __init__(self, *args, **kw): self.args = args; self.__dict__.update(kw)


STUBBED = ('torch', 'cv2', 'habitat', 'habitat.core', 'habitat.core.agent', 'habitat.utils',
           'habitat.utils.visualizations', 'habitat.utils.visualizations.maps', 'PIL', 'PIL.Image', 'swift',
           'swift.infer_engine', 'httpx')


def install_stubs():
    "Replace the heavy modules the official files import at top level (and httpx, imported in the server path)."
    def module(name, **attrs):
        m = types.ModuleType(name); m.__dict__.update(attrs); sys.modules[name] = m; return m
    sys.modules['torch'] = mock.MagicMock(name='torch')
    sys.modules['cv2'] = mock.MagicMock(name='cv2')
    maps = mock.MagicMock(name='habitat.utils.visualizations.maps')
    sys.modules['habitat.utils.visualizations.maps'] = maps
    agent = module('habitat.core.agent', Agent=type('Agent', (), {}))
    vis = module('habitat.utils.visualizations', maps=maps)
    module('habitat', core=module('habitat.core', agent=agent), utils=module('habitat.utils', visualizations=vis))
    image = mock.MagicMock(name='PIL.Image'); sys.modules['PIL.Image'] = image
    module('PIL', Image=image)
    module('swift', infer_engine=module('swift.infer_engine', TransformersEngine=mock.MagicMock(name='TransformersEngine'),
                                        InferRequest=_Record, RequestConfig=_Record))
    err = lambda n: type(n, (Exception,), {})
    module('httpx', Client=mock.MagicMock(name='httpx.Client'), Timeout=mock.MagicMock(name='httpx.Timeout'),
           Limits=mock.MagicMock(name='httpx.Limits'), TimeoutException=err('TimeoutException'),
           NetworkError=err('NetworkError'), ProtocolError=err('ProtocolError'))


def load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    m = importlib.util.module_from_spec(spec); sys.modules[name] = m; spec.loader.exec_module(m)
    return m


# ---------------------------------------------------------------------------------------------------------------
# The official eval scripts' arguments

def argparse_defaults(src: str) -> dict:
    "{dest: default} of every `add_argument` in an official eval script (store_true: False; no default: None)."
    out = {}
    for node in ast.walk(ast.parse(src)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == 'add_argument'):
            continue
        flags = [a.value for a in node.args if isinstance(a, ast.Constant)]
        kw = {k.arg: k.value for k in node.keywords}
        dest = ast.literal_eval(kw['dest']) if 'dest' in kw else next(f for f in flags if f.startswith('--'))[2:].replace('-', '_')
        action = ast.literal_eval(kw['action']) if 'action' in kw else None
        out[dest] = (ast.literal_eval(kw['default']) if 'default' in kw
                     else False if action == 'store_true' else True if action == 'store_false' else None)
    return out


class _Names(dict):
    "The eval script's local names: `args`, builtins, and a placeholder for anything else (paths, ids)."
    def __missing__(self, key):
        if hasattr(__builtins__, key) if not isinstance(__builtins__, dict) else key in __builtins__: raise KeyError(key)
        return f'<{key}>'


def agent_kwargs(src: str, cls: str, args: dict) -> dict:
    "The keyword arguments the eval script passes to `cls(...)`, evaluated with `args` as its parsed arguments."
    calls = [n for n in ast.walk(ast.parse(src)) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == cls]
    if len(calls) != 1: raise RuntimeError(f"expected one {cls}(...) call in the eval script, found {len(calls)}")
    names = _Names(args=SimpleNamespace(**args))
    return {k.arg: eval(compile(ast.Expression(k.value), '<eval script>', 'eval'), {}, names)
            for k in calls[0].keywords}


def shell_passes(src: str, flag: str) -> bool:
    "Whether an official shell script passes `flag` on a line that is not a comment."
    return any(line.strip().startswith(flag) for line in src.splitlines() if not line.lstrip().startswith('#'))


def plain(v):
    "A JSON-able view of a configuration value."
    if isinstance(v, _Record): return {k: plain(x) for k, x in vars(v).items() if k != 'args'}
    if isinstance(v, (tuple, list)): return [plain(x) for x in v]
    if isinstance(v, dict): return {str(k): plain(x) for k, x in v.items()}
    return v


# ---------------------------------------------------------------------------------------------------------------
# Driving the official code

class _Frame:
    "A frame of the history: its index (written out by `save`, so the JPEG paths run)."
    def __init__(self, uid): self.uid = uid
    def save(self, buf, **kw): buf.write(str(self.uid).encode())


class _Engine:
    "Stub ms-swift engine: records the requests, answers with scripted replies."
    def __init__(self, replies): self.replies, self.requests = list(replies), []
    def infer(self, requests, request_config=None, **kw):
        self.requests.append(requests[0])
        msg = SimpleNamespace(content=self.replies.pop(0))
        return [SimpleNamespace(choices=[SimpleNamespace(message=msg)])]


class _Client:
    "Stub httpx client: records the posted payloads, answers 200 with a fixed reply."
    def __init__(self): self.payloads = []
    def post(self, url, json=None, **kw):
        self.payloads.append(json)
        return SimpleNamespace(status_code=200, text='', json=lambda: {'choices': [{'message': {'content': ' ok '}}]},
                               raise_for_status=lambda: None)
    def close(self): pass


class Official:
    def __init__(self, dual, single, dual_args, rxr_args, single_args, tmp: Path):
        self.dual, self.single = dual, single
        self.D, self.S = dual.DualReason_Agent, single.SingleActionAgent
        with contextlib.redirect_stdout(io.StringIO()):
            self.r2r = self.D(**{**dual_args, 'result_path': str(tmp / 'r2r')})
            self.rxr = self.D(**{**rxr_args, 'result_path': str(tmp / 'rxr')})
            self.one = self.S(**single_args)

    # fresh instances ------------------------------------------------------------------------------------------
    def _new(self, cls, configured, reads, **over):
        a = object.__new__(cls)
        for k in reads: setattr(a, k, copy.deepcopy(getattr(configured, k)))
        for k, v in over.items(): setattr(a, k, v)
        return a

    def dual_agent(self, cfg, L=0, **over):
        "A dual agent of configuration `cfg` that has seen L frames (its buffer, if it has one, holds the latest)."
        B = cfg.history_buffer_size
        uids = list(range(0 if B is None else max(0, L - B), L))
        return self._new(self.D, cfg, DUAL_READS, rgb_history=[None] * len(uids), rgb_pil_history=[_Frame(u) for u in uids],
                         rgb_uid_history=uids, _next_frame_uid=L, **over)

    def single_agent(self, L=0):
        return self._new(self.S, self.one, SINGLE_READS, rgb_history=[_Frame(u) for u in range(L)])

    # schedules ------------------------------------------------------------------------------------------------
    def dual_schedule(self, cfg, L, mode):
        _, num_h, num_c, keys = self.dual_agent(cfg, L).get_images_for_modules(mode=mode)
        return list(keys), num_h, num_c

    def single_schedule(self, L):
        a = self.single_agent(L)
        frames = a.select_global_history_images()
        assert [f.uid for f in frames] == a.last_frame_indices
        return list(a.last_frame_indices)

    # one step of act --------------------------------------------------------------------------------------------
    def dual_step(self, cfg, L, instruction, m1_replies, m2_reply):
        "Step L of an episode (L-1 frames seen): the requests to MIA and MAG, the frames, what the agent does."
        a = self.dual_agent(cfg, L - 1)
        a.engine1, a.engine2 = _Engine(m1_replies), _Engine([m2_reply])
        seen = []
        def spy(mode='module1'):
            out = self.D.get_images_for_modules(a, mode=mode); seen.append((mode, list(out[3]), out[1], out[2])); return out
        a.get_images_for_modules = spy
        obs = {'rgb': numpy.zeros((4, 4, 3), dtype='uint8'), 'instruction': {'text': instruction}}
        action = a.act(obs, {})['action']
        m1 = [r.messages for r in a.engine1.requests]; m2 = [r.messages for r in a.engine2.requests]
        return SimpleNamespace(agent=a, action=action, chunk=[action] + list(a.pending_action_list), m1=m1, m2=m2,
                               m1_frames=[s[1] for s in seen if s[0] == 'module1'],
                               m2_frames=[s[1] for s in seen if s[0] == 'module2'])

    def single_step(self, L, instruction, reply):
        a = self.single_agent(L - 1)
        a.engine = _Engine([reply])
        obs = {'rgb': numpy.zeros((4, 4, 3), dtype='uint8'), 'instruction': {'text': instruction}}
        action = a.act(obs, {})['action']
        return SimpleNamespace(agent=a, chunk=[action] + list(a.pending_action_list), msgs=a.engine.requests[0].messages,
                               frames=list(a.last_frame_indices))

    # server mode --------------------------------------------------------------------------------------------
    def dual_server(self, query):
        "The messages `predict_openai` posts for `query` (no frames: the text part and the system turn)."
        client = _Client()
        a = self._new(self.D, self.r2r, DUAL_READS, _http_clients={'http://server': client})
        a.predict_openai('http://server', 'm', query, [], [], 32, 0.0)
        return client.payloads[0]['messages']

    def single_server(self, query):
        client = _Client()
        a = self._new(self.S, self.one, SINGLE_READS, http_client=client, server_url='http://server', last_frame_indices=[])
        a._predict_server(query, [])
        return client.payloads[0]['messages']


def split_messages(msgs):
    "(system text, user content) of a two-turn request."
    assert [m['role'] for m in msgs] == ['system', 'user'], msgs
    return msgs[0]['content'], msgs[1]['content']


def server_text(msgs):
    system, content = split_messages(msgs)
    assert content[-1]['type'] == 'text' and all(c['type'] == 'image_url' for c in content[:-1])
    return system, content[-1]['text']


def render(off: Official) -> tuple[dict, dict]:
    D, S = off.dual, off.single
    systems = {}
    def system(kind, text):
        if systems.setdefault(kind, text) != text: raise RuntimeError(f"{kind}: the system prompt changed between cases")

    # --- schedules: every L for each module
    mia, mia_h, mag, single = {}, {}, {}, {}
    for L in range(1, MAX_L + 1):
        keys, h, c = off.dual_schedule(off.r2r, L, 'module1')
        assert h + c == len(keys)
        mia[str(L)], mia_h[str(L)] = keys, h
        mag[str(L)] = off.dual_schedule(off.r2r, L, 'module2')[0]
        single[str(L)] = off.single_schedule(L)
        assert single[str(L)] == list(S.global_uniform_indices(L))
        # the module-level helper (used outside the agent) agrees with the agent's method under these settings
        frames, h2, c2 = D.get_images_for_modules_from_pil_history(list(range(L)), mode='module1')
        assert (frames, h2, c2) == (keys, h, c), (L, frames, h2, c2, keys, h, c)
        assert D.get_images_for_modules_from_pil_history(list(range(L)), mode='module2')[0] == mag[str(L)]
    schedules = {'mia': mia, 'mia_num_history': mia_h, 'mag': mag, 'single': single}

    # --- dual prompts: one act step per (instruction, L), MIA's reply cycling through SUB_REPLIES
    sub_ids, dual_prompts = list(SUB_REPLIES), []
    for i, iid in enumerate(INSTRUCTIONS):
        for j, L in enumerate(DUAL_PROMPT_LENGTHS):
            rid = sub_ids[(i * len(DUAL_PROMPT_LENGTHS) + j) % len(sub_ids)]
            st = off.dual_step(off.r2r, L, INSTRUCTIONS[iid], [SUB_REPLIES[rid]], MAG_FIXED)
            assert len(st.m1) == 1 and len(st.m1_frames) == 1
            sys1, q1 = split_messages(st.m1[0]); system('dual_local', sys1)
            case = {'id': f'{iid}/L{L}/{rid}', 'instruction': iid, 'L': L, 'mia_reply': rid,
                    'mia_frames': st.m1_frames[0], 'mia_query': q1}
            s, case['mia_server_text'] = server_text(off.dual_server(q1)); system('dual_server', s)
            case['mag_called'] = bool(st.m2)
            if st.m2:
                sys2, q2 = split_messages(st.m2[0]); system('dual_local', sys2)
                case.update(mag_frames=st.m2_frames[0], mag_sub_instruction=st.agent.current_m2_sub_instruction, mag_query=q2)
                s, case['mag_server_text'] = server_text(off.dual_server(q2)); system('dual_server', s)
            dual_prompts.append(case)

    # --- single-model prompts
    single_prompts = []
    for iid in INSTRUCTIONS:
        for L in SINGLE_PROMPT_LENGTHS:
            st = off.single_step(L, INSTRUCTIONS[iid], MAG_FIXED)
            s, q = split_messages(st.msgs); system('single_local', s)
            case = {'id': f'{iid}/L{L}', 'instruction': iid, 'L': L, 'frames': st.frames, 'query': q}
            s, case['server_text'] = server_text(off.single_server(q)); system('single_server', s)
            single_prompts.append(case)

    # --- reading the replies
    parsing = []
    strip_cfg = off._new(off.D, off.r2r, DUAL_READS, strip_m1_recovering_prefix_for_m2=True)
    for rid, reply in REPLIES.items():
        sub = D._extract_m1_sub_instruction(reply.strip())   # predict_swift / predict_openai strip the reply
        as_mia = off.dual_step(off.r2r, PARSE_LENGTH, INSTRUCTIONS['i00_r2r'], [reply], MAG_FIXED)
        assert as_mia.agent.current_m1_answer == sub
        as_mag = off.dual_step(off.r2r, PARSE_LENGTH, INSTRUCTIONS['i00_r2r'], [M1_FIXED], reply)
        as_single = off.single_step(PARSE_LENGTH, INSTRUCTIONS['i00_r2r'], reply)
        case = {'reply': rid, 'mia_sub_instruction': sub, 'mia_stop': not as_mia.m2,
                'mia_recovering': bool(D.M1_RECOVERING_PREFIX_RE.search(sub)),
                'mag_sub_instruction': as_mia.agent.current_m2_sub_instruction if as_mia.m2 else None,
                'mag_sub_instruction_stripped': strip_cfg._format_m2_sub_instruction(sub),
                'mia_step_actions': as_mia.chunk,
                'mag_actions_parsed': off.dual_agent(off.r2r).parse_action_string(reply),
                'mag_actions': as_mag.chunk,
                'single_actions_parsed': S.parse_action_string(reply),
                'single_actions': as_single.chunk}
        parsing.append(case)

    # --- RxR's one-shot MIA re-segmentation (--enable_m1_recursive_split)
    rx_mia, rx_h = {}, {}
    for L in range(1, MAX_L + 1):
        keys, h, c = off.dual_schedule(off.rxr, L, 'module1')
        rx_mia[str(L)], rx_h[str(L)] = keys, h
    decisions = []
    reseg_replies = {**SUB_REPLIES, **{k: OTHER_REPLIES[k] for k in ('r30_reseg_30_chars', 'r31_reseg_31_chars')}}
    for rid, reply in reseg_replies.items():
        st = off.dual_step(off.rxr, PARSE_LENGTH, INSTRUCTIONS['i00_r2r'], [reply, RESEG_SECOND], MAG_FIXED)
        case = {'reply': rid, 'mia_calls': len(st.m1), 'mia_sub_instruction': st.agent.current_m1_answer,
                'mag_called': bool(st.m2), 'mag_sub_instruction': st.agent.current_m2_sub_instruction if st.m2 else None}
        if len(st.m1) > 1: case['second_mia_query'] = split_messages(st.m1[1])[1]
        decisions.append(case)
    reseg = {'note': "RxR eval (scripts/eval_qwen2_5_dual_rxr.sh passes --enable_m1_recursive_split): MIA's frames "
                     "and the one-shot re-segmentation (route2step: interface.released_template(True), MIA in modules.models)",
             'settings': {k: plain(getattr(off.rxr, k)) for k in ('m1_history_frames', 'm1_current_frames',
                                                                  'history_buffer_size', 'enable_m1_recursive_split')},
             'second_mia_reply': RESEG_SECOND, 'length': PARSE_LENGTH,
             'mia': rx_mia, 'mia_num_history': rx_h, 'decisions': decisions}

    cases = {'inputs': {'instructions': INSTRUCTIONS, 'replies': REPLIES, 'mia_fixed_reply': M1_FIXED,
                        'mag_fixed_reply': MAG_FIXED, 'parse_length': PARSE_LENGTH},
             'system_prompts': systems, 'schedules': schedules, 'dual_prompts': dual_prompts,
             'single_prompts': single_prompts, 'parsing': parsing, 'mia_resegmentation': reseg}
    return cases, systems


HOW = {
    'schedules': "DualReason_Agent.get_images_for_modules(mode='module1' | 'module2') on an agent that has seen L frames "
                 "(frame uids 0..L-1; num_history is its num_h), SingleActionAgent.select_global_history_images "
                 "(global_uniform_indices); checked against get_images_for_modules_from_pil_history",
    'dual_prompts': "one DualReason_Agent.act step at history length L with stub engines: mia_query / mag_query are the "
                    "user text of the requests predict_swift builds (_build_m1_prompt, build_m2_prompt), mia_frames / "
                    "mag_frames the frame uids get_images_for_modules picked, mag_sub_instruction the text MAG got "
                    "from MIA's scripted reply `mia_reply`; *_server_text is the text part predict_openai posts for "
                    "the same query; mag_called is false when the agent stopped on MIA's reply",
    'single_prompts': "one SingleActionAgent.act step (build_action_prompt via _predict_local); server_text from _predict_server",
    'parsing': "mia_sub_instruction: _extract_m1_sub_instruction(reply.strip()); mia_stop: the act step with the reply as "
               "MIA's never called MAG; mia_recovering: M1_RECOVERING_PREFIX_RE.search; mag_sub_instruction: what act "
               "handed MAG (_format_m2_sub_instruction(_apply_m2_recover_limit(...))), None on a stop; "
               "mag_sub_instruction_stripped: _format_m2_sub_instruction with strip_m1_recovering_prefix_for_m2; "
               "mia_step_actions: the chunk of the act step with the reply as MIA's (MAG answering mag_fixed_reply); "
               "*_actions_parsed: parse_action_string; mag_actions / single_actions: the chunk act queued (returned "
               "action + pending), with the reply as MAG's (MIA answering mia_fixed_reply) / the single model's",
}


# ---------------------------------------------------------------------------------------------------------------
# Output

def dumps(o, indent=0, width=160) -> str:
    "JSON, one line for anything short or for a list of scalars, indented otherwise."
    flat = json.dumps(o, ensure_ascii=False)
    if len(flat) + indent <= width or (isinstance(o, list) and all(not isinstance(x, (list, dict)) for x in o)) \
            or not isinstance(o, (list, dict)) or not o:
        return flat
    pad, inner = ' ' * indent, ' ' * (indent + 1)
    if isinstance(o, dict):
        return '{\n' + ',\n'.join(f'{inner}{json.dumps(k, ensure_ascii=False)}: {dumps(v, indent + 1, width)}'
                                  for k, v in o.items()) + f'\n{pad}}}'
    return '[\n' + ',\n'.join(f'{inner}{dumps(v, indent + 1, width)}' for v in o) + f'\n{pad}]'


def cases_digest(cases: dict) -> str:
    return sha256(json.dumps(cases, ensure_ascii=False, sort_keys=True, separators=(',', ':')).encode())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--official', required=True, type=Path, help="the official repository: a git mirror / clone, or a folder of its files")
    p.add_argument('--commit', default=PINNED_COMMIT)
    p.add_argument('--out', type=Path, default=DEFAULT_OUT)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='r2s_official_') as tmp:
        tmp = Path(tmp)
        src = tmp / 'src'; src.mkdir()
        commit, verified, digests = extract(a.official.resolve(), a.commit, src)
        install_stubs()
        dual, single = load(src / DUAL, '_official_agent_dual'), load(src / SINGLE, '_official_agent_single')

        dual_src, single_src = (src / DUAL_EVAL).read_text(), (src / SINGLE_EVAL).read_text()
        r2r_sh, rxr_sh = (src / R2R_SH).read_text(), (src / RXR_SH).read_text()
        assert not shell_passes(r2r_sh, '--enable_m1_recursive_split') and shell_passes(rxr_sh, '--enable_m1_recursive_split')
        dual_defaults = argparse_defaults(dual_src)
        r2r_args = {**dual_defaults, **R2R_OVERRIDES}
        rxr_args = {**dual_defaults, **RXR_OVERRIDES}
        single_args = argparse_defaults(single_src)
        dual_kw = agent_kwargs(dual_src, 'DualReason_Agent', r2r_args)
        rxr_kw = agent_kwargs(dual_src, 'DualReason_Agent', rxr_args)
        single_kw = agent_kwargs(single_src, 'SingleActionAgent', single_args)
        if not single_kw.get('model_path') and not single_kw.get('server_url'): single_kw['model_path'] = '<model_path>'
        off = Official(dual, single, dual_kw, rxr_kw, single_kw, tmp)
        cases, _ = render(off)

        settings = {
            'dual_r2r': {k: plain(getattr(off.r2r, k)) for k in DUAL_READS[:DUAL_READS.index('rgb_history')]},
            'single': {k: plain(getattr(off.one, k)) for k in SINGLE_READS[:SINGLE_READS.index('rgb_history')]},
            'from': f"the argparse defaults of {DUAL_EVAL} / {SINGLE_EVAL}, with {R2R_OVERRIDES} as {R2R_SH} passes "
                    f"them (RxR: {RXR_OVERRIDES}, {RXR_SH}), through the agents' own __init__",
        }
    fixture = {
        'source': {'repo': REPO_NAME, 'commit': commit, 'read_from_git_at_commit': verified, 'files': digests},
        'generated_by': 'tools/render_official_golden.py',
        'environment': {'python': platform.python_version(), 'numpy': numpy.__version__,
                        'stubbed_modules': list(STUBBED)},
        'how': HOW,
        'settings': settings,
        'cases_sha256': cases_digest(cases),
        'cases': cases,
    }
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(dumps(fixture) + '\n', encoding='utf-8')
    n = {k: (len(v) if isinstance(v, list) else {kk: len(vv) for kk, vv in v.items() if isinstance(vv, (dict, list))})
         for k, v in cases.items() if k not in ('inputs', 'system_prompts')}
    print(f"wrote {a.out} ({a.out.stat().st_size / 1e3:.0f} kB) from {REPO_NAME}@{commit[:12]}: {n}")


if __name__ == '__main__':
    main()
