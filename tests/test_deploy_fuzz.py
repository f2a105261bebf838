"""The deployment server fuzzed from its own OpenAPI schema (schemathesis, every check, in-process through ASGI: no
socket is opened), with and without the token. Every answer must be a status the schema documents, never a 5xx; no
trial log may be corrupted or left without its end line; no session may outlive its TTL. Bounded: a fixed seed, a few
examples per operation (no time limit: what runs is the same however fast the machine is)."""
import collections
import pytest

schemathesis = pytest.importorskip('schemathesis')
pytest.importorskip('fastapi')

from schemathesis.engine import events, from_schema

from route2step.core import MOVE_FORWARD, STOP
from route2step.deployment.limits import ServerConfig
from route2step.deployment.trial_logs import check_trial_log, read_trials, read_trial_log, trial_log_paths
from route2step.deployment.auth import Tokens, new_token
from route2step.deployment.sessions import TrialRegistry
from route2step.deployment.deploy import create_app

# schemathesis's default expected statuses of its positive-data check (a 5xx is failed by its not_a_server_error check)
POSITIVE = ['2xx', '3xx', '401', '403', '404', '409', '429', '5xx']
# schemathesis's own expected statuses, but for three answers the protocol gives to requests its schema calls well
# formed and JSON Schema cannot describe: 410 from a session that stateful testing has ended; send_frame's 400 for a
# body that is not a JPEG (the schema says image/jpeg, it cannot check the bytes); end_session's 422 for
# waypoints_reached > sub_instructions_total (a relation between two fields). bench/server_security.py uses the same.
EXPECTED = {'checks': {'enabled': True, 'positive_data_acceptance': {'expected-statuses': POSITIVE + ['410']}},
            'operations': [{'include-operation-id': op, 'checks': {'positive_data_acceptance': {'expected-statuses': POSITIVE + ['410', code]}}}
                           for op, code in (('send_frame', '400'), ('end_session', '422'))]}
TTL = 30.0          # seconds of the registry's clock, which the test moves on by STEP before every request
STEP = 7.0


class Walker:
    "Forward three times, then STOP (enough to reach every branch of the frame protocol)."
    decisions = []
    def reset(self, instruction): self.n = 0
    def act(self, frame):
        self.n += 1
        return MOVE_FORWARD if self.n <= 3 else STOP


def run_schema(schema):
    """Every schemathesis scenario of `schema`: (requests, statuses seen, failed checks, requests by phase, operations sent
    requests outside stateful testing). bench/server_security.py runs the live server through it too."""
    statuses, failures, phases, n, labels = collections.Counter(), collections.Counter(), collections.Counter(), 0, set()
    for ev in from_schema(schema).execute():
        if isinstance(ev, events.ScenarioFinished):
            got = {cid: (i.response.status_code if i.response is not None else None) for cid, i in ev.recorder.interactions.items()}
            n += len(got); statuses.update(got.values()); phases[ev.phase.name] += len(got)
            if got and ev.phase.name != 'STATEFUL_TESTING': labels.add(ev.recorder.label)
            for cid, checks in ev.recorder.checks.items():
                for c in checks:
                    if c.status.name == 'FAILURE':
                        f = c.failure_info.failure if c.failure_info else None
                        failures[(c.name, ev.recorder.label, got.get(cid), str(getattr(f, 'message', ''))[:300])] += 1
        elif isinstance(ev, (events.FatalError, events.NonFatalError)):
            failures[('error', str(ev))] += 1
    return n, statuses, failures, phases, labels


def fuzz(tmp_path, *, send_token: bool, max_examples: int):
    "One schemathesis run; (registry, requests made, statuses seen, failed checks, sessions served after their TTL, clock)."
    now = [1000.0]
    reg = TrialRegistry(Walker, ServerConfig(log_dir=str(tmp_path / 'logs'), session_ttl_s=TTL, verdict_ttl_s=TTL,
                                             max_sessions=1000, max_sessions_per_token=50),
                        clock=lambda: now[0])
    token = new_token()
    app = create_app(reg, Tokens([token]), reap_every_s=3600)       # the test's clock; requests reap, and the test at the end
    config = {'seed': 20, 'workers': 1, 'warnings': False,                     # bounded by the example counts, not the clock
              'generation': {'max-examples': max_examples, 'mode': 'all'},
              'phases': {'stateful': {'max-steps': 6, 'generation': {'max-examples': 4}}},
              **EXPECTED}
    if send_token: config['headers'] = {'Authorization': f'Bearer {token}'}
    served_late = []                                        # (session, status): answered after it was idle for longer than TTL
    async def clocked(scope, receive, send):               # each request comes STEP seconds after the one before
        if scope['type'] != 'http' or scope['path'] == '/openapi.json': return await app(scope, receive, send)
        now[0] += STEP
        idle = {s.session_id: now[0] - s.last_seen for s in list(reg.sessions.values())}
        status = []
        async def send_status(message):
            if message['type'] == 'http.response.start': status.append(message['status'])
            await send(message)
        await app(scope, receive, send_status)
        sid = scope['path'].split('/')[2] if scope['path'].startswith('/sessions/') else None
        if sid in idle and idle[sid] > TTL and status and status[0] < 300: served_late.append((sid, status[0]))
    schema = schemathesis.openapi.from_asgi('/openapi.json', clocked, config=schemathesis.Config.from_dict(config))

    n, statuses, failures, phases, labels = run_schema(schema)
    print('requests by phase', dict(phases))
    operations = {f'{m.upper()} {p}' for p, item in app.openapi()['paths'].items() for m in item}
    return reg, n, statuses, failures, served_late, now, phases, labels, operations


@pytest.mark.parametrize('send_token', [True, False])
def test_fuzzed_from_its_schema(tmp_path, send_token, record_property):
    reg, n, statuses, failures, served_late, now, phases, labels, operations = fuzz(tmp_path, send_token=send_token, max_examples=10)
    print(f'\nfuzzing {"with" if send_token else "without"} the token: {n} requests, statuses {dict(sorted(statuses.items()))}')
    for k, v in failures.items(): print(v, k)
    record_property('requests', n); record_property('statuses', dict(statuses))
    assert labels == operations, operations ^ labels          # every operation of the schema was sent requests
    assert all(phases[p] > 0 for p in ('COVERAGE', 'FUZZING', 'STATEFUL_TESTING')), phases   # by every phase that generates
    assert not failures, failures
    assert not [s for s in statuses if s is None or s >= 500]
    assert served_late == []                  # no session answered once idle for longer than its TTL
    if not send_token:                       # no session can be opened without the token
        assert set(statuses) <= {200, 401, 405} and statuses[401] > 0
        assert trial_log_paths(reg.log_dir) == []
    else:
        assert statuses[201] > 0             # sessions were opened (and driven through the links)
    open_now = set(reg.sessions)
    now[0] += TTL + 1                         # past every TTL: the reaper closes whatever is still open
    assert set(reg.reap()) == open_now and reg.sessions == {} and reg.overdue() == []
    logs = trial_log_paths(reg.log_dir)
    assert all(check_trial_log(p) == [] for p in logs), [check_trial_log(p) for p in logs][:3]
    assert len(read_trials(reg.log_dir)) == len(logs) == reg.trials_logged
    reg.flush_rejects()                       # the counts still held (a server writes them at shutdown)
    rejects = read_trial_log(reg.log_dir / 'rejects.jsonl') if (reg.log_dir / 'rejects.jsonl').exists() else []
    # one line per client per interval, each counting the requests it stands for: they add up to every refusal
    assert sum(r['count'] for r in rejects) == reg.rejects_logged and all(r['status'] in (401, 403, None) for r in rejects)
    assert len(rejects) < max(reg.rejects_logged, 2)
    if not send_token: assert reg.rejects_logged == statuses[401]
