"""The deployment server under hostile and faulty conditions (issue: the server under hostile and faulty conditions).
Writes results/bench/server_security.json.

The server runs as its own process (`deploy.serve`, the HTTP stack `route2step serve` runs, with a bearer token) over a
scripted agent (forward, forward, STOP: the agent's cost is not what is measured here), on loopback. Measured:

  log_flood            10,000 requests without a token, with hostile paths (%0A and a fake `route2step deploy:` line,
                       %1B[ ANSI escapes, 2,000-character paths), over 8 connections: bytes added to the log folder and
                       to the server's stdout/stderr, and control characters found in either (gate: <= 64 KB, none)
  frame_memory         32 concurrent maximal frames (1280x720 noise JPEGs, the largest decoded size accepted), then 32
                       concurrent 4096x4096 JPEGs (refused from their header), one per open session: the server
                       process's peak RSS (VmHWM) above its idle RSS (gate: <= 300 MiB)
  retried_opens        20 rounds of 32 concurrent opens with one client_token: sessions created per round (gate: 1)
  crash_recovery       5 trials open with frames, the server SIGKILLed, started again on its log folder: trial logs
                       ending with an end line, and the trials its /health counts (gate: 100%, all)
  slow_clients         50 connections that send half a request head and wait: a normal request is still served, and
                       the server closes them (request_header_timeout_s)
  schema_fuzz          schemathesis, every check, from the server's own OpenAPI schema against the live process with the
                       token (tests/test_deploy_fuzz.py's settings, more examples) (gate: >= 5,000 cases, 0 server
                       errors, 0 failures)
Run: make bench, or python bench/server_security.py."""
import json, os, re, signal, socket, subprocess, sys, tempfile, threading, time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

CONTROL = re.compile(rb'[\x00-\x08\x0b-\x1f\x7f]')          # any control byte but tab and newline


class Walker:
    "Forward, forward, STOP."
    def __init__(self): self.decisions = []
    def reset(self, instruction): self.n = 0
    def act(self, frame):
        self.n += 1
        return 1 if self.n <= 2 else 0


def child(port, log_dir, token, sessions=64):
    "The server process: serve() over the scripted agent until SIGINT/SIGTERM."
    from route2step.deployment.limits import ServerConfig
    from route2step.deployment.auth import Tokens
    from route2step.deployment.deploy import serve
    cfg = ServerConfig(log_dir=str(log_dir), max_sessions=sessions, max_sessions_per_token=sessions, request_header_timeout_s=2.0)
    reg = serve(Walker, cfg, method='scripted', port=port, tokens=Tokens([token]))
    print(f'stopped; {reg.trials_logged} trial(s) logged, {reg.rejects_logged} request(s) refused', flush=True)


def free_port():
    with socket.socket() as s: s.bind(('127.0.0.1', 0)); return s.getsockname()[1]


class Server:
    "The server process, its stdout/stderr in files."
    def __init__(self, log_dir, token, out_dir, tag, sessions=64):
        self.port, self.url, self.token = free_port(), None, token
        self.url = f'http://127.0.0.1:{self.port}'
        self.out = Path(out_dir) / f'{tag}.out'
        self.f = open(self.out, 'ab')
        code = f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import server_security as b; b.child({self.port}, {str(log_dir)!r}, {token!r}, {sessions})"
        self.p = subprocess.Popen([sys.executable, '-c', code], stdout=self.f, stderr=subprocess.STDOUT)
        import httpx
        deadline = time.monotonic() + 60
        while True:
            try:
                if httpx.get(self.url + '/health', timeout=1).status_code == 200: break
            except httpx.HTTPError: pass
            if self.p.poll() is not None or time.monotonic() > deadline: raise RuntimeError(f'server did not start: {self.out.read_text()[-2000:]}')
            time.sleep(0.1)
    @property
    def headers(self): return {'Authorization': f'Bearer {self.token}'}
    def rss_mib(self, field='VmRSS'):
        for line in Path(f'/proc/{self.p.pid}/status').read_text().splitlines():
            if line.startswith(field + ':'): return int(line.split()[1]) / 1024
    def stop(self, sig=signal.SIGTERM):
        self.p.send_signal(sig); self.p.wait(timeout=60); self.f.close()
        return self.p.returncode


def folder_bytes(d):
    return sum(p.stat().st_size for p in Path(d).rglob('*') if p.is_file())


def log_flood(tmp, n=10_000):
    import httpx
    from route2step.deployment.auth import new_token
    logs = tmp / 'flood'; srv = Server(logs, new_token(), tmp, 'flood')
    before, out_before = folder_bytes(logs), srv.out.stat().st_size
    hostile = ['/sessions/%0Aroute2step%20deploy:%20refused%20nothing%0A/frames', '/sessions/%1B[31mred%1B[0m%1B[2J',
               '/' + 'a' * 2000, '/sessions/x/end%0D%0Afake', '/openapi.json%00', '/sessions/\u2028/frames']
    def worker(k):
        with httpx.Client(base_url=srv.url, timeout=30) as c:
            for i in range(k, n, 8):
                c.post(hostile[i % len(hostile)] + f'?i={i}', content=b'x', headers={'Authorization': 'Bearer wrong-token-0123456789'} if i % 2 else {})
    t0 = time.perf_counter()
    with ThreadPoolExecutor(8) as ex: list(ex.map(worker, range(8)))
    seconds = time.perf_counter() - t0
    srv.stop()
    added_logs, added_out = folder_bytes(logs) - before, srv.out.stat().st_size - out_before
    blobs = [p.read_bytes() for p in logs.rglob('*') if p.is_file()] + [srv.out.read_bytes()]
    lines = [json.loads(l) for p in logs.glob('rejects.jsonl*') for l in p.read_text().splitlines() if l.strip()]
    return {'requests': n, 'seconds': round(seconds, 1), 'bytes_added_to_logs': added_logs, 'bytes_added_to_terminal': added_out,
            'bytes_added': added_logs + added_out, 'control_characters': sum(len(CONTROL.findall(b)) for b in blobs),
            'reject_lines': len(lines), 'refused_counted_in_lines': sum(l.get('count', 1) for l in lines)}


def maximal_jpeg(w, h, quality, seed=0):
    from PIL import Image
    import io
    rng = np.random.default_rng(seed)
    buf = io.BytesIO(); Image.fromarray((rng.random((h, w, 3)) * 255).astype(np.uint8)).save(buf, format='JPEG', quality=quality)
    return buf.getvalue()


def frame_memory(tmp, n=32):
    import httpx
    from route2step.deployment.limits import ServerConfig
    from route2step.deployment.auth import new_token
    cfg = ServerConfig()
    srv = Server(tmp / 'memory', new_token(), tmp, 'memory')
    q = 95
    big = maximal_jpeg(1280, 720, q)
    while len(big) > cfg.max_frame_bytes: q -= 5; big = maximal_jpeg(1280, 720, q)
    bomb = maximal_jpeg(4096, 4096, 5)
    with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=120) as c:
        sids = [c.post('/sessions', json={'instruction': f'Go to door {i}.'}).json()['session_id'] for i in range(2 * n)]
    time.sleep(1.0)
    idle = srv.rss_mib()
    def send(args):
        sid, body = args
        with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=300) as c:
            return c.post(f'/sessions/{sid}/frames', params={'frame_index': 0}, content=body, headers={'content-type': 'image/jpeg'}).status_code
    start = threading.Barrier(n)
    def at_once(args): start.wait(); return send(args)
    with ThreadPoolExecutor(n) as ex: accepted = list(ex.map(at_once, [(s, big) for s in sids[:n]]))
    start = threading.Barrier(n)
    with ThreadPoolExecutor(n) as ex: refused = list(ex.map(at_once, [(s, bomb) for s in sids[n:]]))
    peak = srv.rss_mib('VmHWM')
    srv.stop()
    return {'concurrent_frames': n, 'accepted_frame': f'1280x720 noise JPEG, quality {q}, {len(big)} bytes',
            'refused_frame': f'4096x4096 JPEG, {len(bomb)} bytes', 'accepted_statuses': sorted(set(accepted)),
            'refused_statuses': sorted(set(refused)), 'idle_rss_mib': round(idle, 1), 'peak_rss_mib': round(peak, 1),
            'peak_above_idle_mib': round(peak - idle, 1)}


def retried_opens(tmp, rounds=20, n=32):
    import httpx
    from route2step.deployment.auth import new_token
    srv = Server(tmp / 'opens', new_token(), tmp, 'opens')
    created = []
    for r in range(rounds):
        start = threading.Barrier(n)
        def open_(i):
            with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=120) as c:
                start.wait()
                return c.post('/sessions', json={'instruction': 'Go.', 'client_token': f'round-{r}'}).json()['session_id']
        with ThreadPoolExecutor(n) as ex: got = set(ex.map(open_, range(n)))
        created.append(len(got))
        with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=60) as c:
            for sid in got: c.post(f'/sessions/{sid}/end', json={'outcome': 'aborted'})
    logs = len([p for p in (tmp / 'opens').glob('*.jsonl') if p.name not in ('trials.jsonl', 'rejects.jsonl')])
    srv.stop()
    return {'rounds': rounds, 'concurrent_opens': n, 'sessions_per_round': sorted(set(created)),
            'duplicate_sessions': sum(c - 1 for c in created), 'trial_logs': logs}


def crash_recovery(tmp, k=5):
    import httpx
    from route2step.deployment.limits import encode_jpeg
    from route2step.deployment.trial_logs import check_trial_log, read_trials, trial_log_paths
    from route2step.deployment.auth import new_token
    logs, token = tmp / 'crash', new_token()
    srv = Server(logs, token, tmp, 'crash')
    frame = encode_jpeg(np.zeros((48, 64, 3), np.uint8))
    with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=60) as c:
        done = c.post('/sessions', json={'instruction': 'Go.'}).json()['session_id']
        c.post(f'/sessions/{done}/end', json={'outcome': 'success'})
        for i in range(k):
            sid = c.post('/sessions', json={'instruction': f'Trial {i}.'}).json()['session_id']
            for f in range(i % 2 + 1): c.post(f'/sessions/{sid}/frames', params={'frame_index': f}, content=frame, headers={'content-type': 'image/jpeg'})
    rc = srv.stop(signal.SIGKILL)
    open_after_kill = sum(bool(check_trial_log(p)) for p in trial_log_paths(logs))
    srv = Server(logs, token, tmp, 'crash')
    with httpx.Client(base_url=srv.url, headers=srv.headers, timeout=60) as c: counted = c.get('/health').json()['trials_logged']
    srv.stop()
    paths = trial_log_paths(logs)
    ended = sum(check_trial_log(p) == [] for p in paths)
    return {'trials': k + 1, 'killed_with': 'SIGKILL', 'server_exit': rc, 'logs_without_end_after_kill': open_after_kill,
            'logs_ending_with_end_line': ended, 'trial_logs': len(paths), 'share_ended_pct': 100.0 * ended / len(paths),
            'counted_by_health_after_restart': counted, 'outcomes': sorted(e['outcome'] for e in read_trials(logs)),
            'summary_printed_on_sigterm': 'stopped;' in (tmp / 'crash.out').read_text()}


def slow_clients(tmp, n=50):
    import httpx
    from route2step.deployment.auth import new_token
    srv = Server(tmp / 'slow', new_token(), tmp, 'slow')
    held = []
    for _ in range(n):
        s = socket.create_connection(('127.0.0.1', srv.port), timeout=30); s.sendall(b'POST /sessions HTTP/1.1\r\nHost: x\r\n'); held.append(s)
    t0 = time.perf_counter()
    served = httpx.get(srv.url + '/health', headers=srv.headers, timeout=30).status_code
    ms = 1000 * (time.perf_counter() - t0)
    closed = sum(s.recv(1) == b'' for s in held)
    waited = time.perf_counter() - t0
    for s in held: s.close()
    srv.stop()
    return {'half_open_connections': n, 'normal_request_status': served, 'normal_request_ms': round(ms, 1),
            'closed_by_server': closed, 'seconds_until_all_closed': round(waited, 1), 'request_header_timeout_s': 2.0}


def schema_fuzz(tmp, max_examples=1100):
    "Schemathesis, every check, against the live server with its token (the same settings as tests/test_deploy_fuzz.py)."
    import schemathesis
    from route2step.deployment.trial_logs import check_trial_log, trial_log_paths
    from route2step.deployment.auth import new_token
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'tests'))
    from test_deploy_fuzz import EXPECTED, run_schema
    srv = Server(tmp / 'fuzz', new_token(), tmp, 'fuzz', sessions=100_000)
    config = {'seed': 20, 'workers': 1, 'warnings': False, 'headers': srv.headers,
              'generation': {'max-examples': max_examples, 'mode': 'all'},
              'phases': {'stateful': {'max-steps': 10, 'generation': {'max-examples': 100}}},
              **EXPECTED}
    schema = schemathesis.openapi.from_url(srv.url + '/openapi.json', config=schemathesis.Config.from_dict(config))
    t0 = time.perf_counter()
    n, statuses, failures, _, _ = run_schema(schema)
    seconds = time.perf_counter() - t0
    srv.stop()
    bad_logs = [p.name for p in trial_log_paths(tmp / 'fuzz') if check_trial_log(p)]
    return {'cases': n, 'seconds': round(seconds, 1), 'statuses': {str(k): v for k, v in sorted(statuses.items(), key=lambda x: str(x[0]))},
            'server_errors': sum(v for k, v in statuses.items() if k is None or k >= 500), 'failures': sum(failures.values()),
            'failure_examples': [str(k) for k in list(failures)[:5]], 'incomplete_trial_logs_after_sigterm': len(bad_logs)}


def main():
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from route2step.provenance import find_repo_root, write_bench
    root = find_repo_root()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        fig = {}
        for name, fn in (('log_flood', log_flood), ('frame_memory', frame_memory), ('retried_opens', retried_opens),
                         ('crash_recovery', crash_recovery), ('slow_clients', slow_clients), ('schema_fuzz', schema_fuzz)):
            t0 = time.perf_counter(); fig[name] = fn(tmp); fig[name]['bench_seconds'] = round(time.perf_counter() - t0, 1)
            print(name, json.dumps(fig[name]), flush=True)
    F = fig
    fig['gates'] = {
        'log_flood: <= 64 KB added, no control character': F['log_flood']['bytes_added'] <= 64 * 1024 and F['log_flood']['control_characters'] == 0,
        'frame_memory: peak <= 300 MiB above idle': F['frame_memory']['peak_above_idle_mib'] <= 300,
        'retried_opens: 0 duplicate sessions': F['retried_opens']['duplicate_sessions'] == 0,
        'crash_recovery: 100% of trial logs end, all counted': F['crash_recovery']['share_ended_pct'] == 100.0
            and F['crash_recovery']['counted_by_health_after_restart'] == F['crash_recovery']['trials'],
        'slow_clients: a normal client served, every half-open connection closed': F['slow_clients']['normal_request_status'] == 200
            and F['slow_clients']['closed_by_server'] == F['slow_clients']['half_open_connections'],
        'schema_fuzz: >= 5,000 cases, 0 server errors, 0 failures': F['schema_fuzz']['cases'] >= 5000
            and F['schema_fuzz']['server_errors'] == 0 and F['schema_fuzz']['failures'] == 0,
    }
    path = write_bench('server_security', fig, out_dir=root / 'results' / 'bench',
                       goals={k: 'true' for k in fig['gates']}, notes='python bench/server_security.py')
    print(f'wrote {path}: ' + ', '.join(f"{k}: {'holds' if v else 'FAILS'}" for k, v in fig['gates'].items()))
    return 0 if all(fig['gates'].values()) else 1


if __name__ == '__main__':
    sys.exit(main())
