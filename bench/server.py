"""Load test of the deployment server on loopback (issue: transfer and real-world deployment). Writes results/bench/server.json.

The server runs as its own process (`route2step serve`, the Route2Step agent: level-separated MIA + MAG checkpoints of
the embedded profile when trained, else freshly initialised tiny models of the same architecture). N simulated robots,
each its own process with its own embedded-world renderer, run trials on val_unseen episodes back to back for a
bounded time, streaming JPEG frames (128x96) and executing the actions they get. Alongside them: one robot that
vanishes mid-trial (never ends its session) and one that sends malformed requests (bad JPEG, wrong content type,
oversized body, out-of-order frame) inside a live trial. At the time limit each robot ends its trial in flight as
`aborted`; the server is then stopped with SIGINT. Measured, per run of N robots:

  requests_per_s                      frame requests answered per second (all robots together)
  latency_ms_p50 / p95 / p99          frame request round trip as the robot sees it (JPEG encode excluded)
  replan_latency_ms_p50 / p95         the same for frames that started a re-planning round (MIA + MAG inference)
  errors                              unexpected failures (a 5xx, a transport error, a 4xx on a well-formed request)
  expected_rejections                 4xx answers to the malformed requests, which must all be 4xx (never 5xx)
  trials_started / trials_logged      sessions opened by the robots / trial logs the server wrote
  incomplete_logs                     trial logs without start, every frame in order and one end line (must be 0)
  abandoned_closed                    the vanished robot's trial closed as `abandoned` after the TTL (must be true)
  lookup_requests_per_s / p50 / p95   300 sequential GET /sessions/<unknown id> (404) after the run: the HTTP, token and
                                      lookup cost alone, without inference
  auth / unauthenticated_rejected     each N is run twice, without and with a bearer token (the server's --no-auth, then
                                      $ROUTE2STEP_TOKEN); with the token, requests without one must all be 401
Run: make bench, or python bench/server.py [--robots 1 4] [--seconds 60]."""
import argparse, json, multiprocessing as mp, os, signal, socket, subprocess, sys, tempfile, time
from pathlib import Path

import numpy as np


def robot(idx, url, world, deadline, out, token=None):
    "One simulated robot: trials back to back until the deadline; per-frame (latency ms, replanned) and errors."
    import httpx
    from route2step.data import load_split
    from route2step.world.embedded import EmbeddedEnv
    from route2step.deployment.robot import SimulatedDriver, run_trial, ServerError, robot_client
    from route2step.navigation.variants import pick_episodes
    sp = load_split(Path(world) / 'datasets' / 'R2R_embedded' / 'val_unseen' / 'val_unseen.json.gz')
    eps = pick_episodes(sp.episodes, 25)
    env = EmbeddedEnv(str(Path(world) / 'scene_datasets'), width=128, height=96)

    class TimeUp(Exception): pass

    class Timed(SimulatedDriver):
        def execute(self, action):
            if time.time() > deadline: raise TimeUp('load test time limit')
            super().execute(action)

    rec = {'latencies': [], 'replanned': [], 'errors': [], 'sessions': [], 'trials': 0, 'aborted': 0}
    def seen(reply, ms): rec['latencies'].append(ms); rec['replanned'].append(bool(reply['replanned']))
    k = idx
    with robot_client(url, token, timeout=60) as http:
        while time.time() < deadline:
            e = eps[k % len(eps)]; k += 7
            try:
                r = run_trial(http, Timed(env, e, heading_jitter_deg=10, seed=k), e.instruction_text, task_id=f'load-{e.episode_id}',
                              robot_id=f'robot-{idx}', max_steps=150, retries=0, on_frame=seen)
                rec['sessions'].append(r.session_id); rec['trials'] += 1
            except TimeUp:
                rec['aborted'] += 1
            except (ServerError, httpx.HTTPError) as ex:
                rec['errors'].append(f'{type(ex).__name__}: {ex}')
    env.close()
    Path(out).write_text(json.dumps(rec))


def misbehaving(url, world, out, token=None):
    "A robot that vanishes mid-trial, and one that sends malformed requests inside a live trial."
    import httpx
    from route2step.deployment.limits import encode_jpeg
    rng = np.random.default_rng(0)
    frame = encode_jpeg((rng.random((96, 128, 3)) * 255).astype(np.uint8))
    rec = {'vanished': None, 'rejections': [], 'errors': [], 'unauthenticated': []}
    if token:                                                        # no token, a wrong one: 401, whatever the request
        with httpx.Client(base_url=url, timeout=60) as c:
            for h in ({}, {'Authorization': 'Bearer not-the-token-0123456789'}):
                rec['unauthenticated'] += [c.post('/sessions', json={'instruction': 'Go.'}, headers=h).status_code,
                                           c.post('/sessions/x/frames', params={'frame_index': 0}, content=frame, headers={'content-type': 'image/jpeg', **h}).status_code]
    with httpx.Client(base_url=url, timeout=60, headers={'Authorization': f'Bearer {token}'} if token else {}) as c:
        sid = c.post('/sessions', json={'instruction': 'Walk to the kitchen and stop by the table.', 'robot_id': 'vanishes'}).json()['session_id']
        for i in range(3): c.post(f'/sessions/{sid}/frames', params={'frame_index': i}, content=frame, headers={'content-type': 'image/jpeg'})
        rec['vanished'] = sid                                        # ... and never ends it
        sid = c.post('/sessions', json={'instruction': 'Go past the sofa and wait at the door.', 'robot_id': 'malformed'}).json()['session_id']
        post = lambda i, body, ct='image/jpeg': c.post(f'/sessions/{sid}/frames', params={'frame_index': i}, content=body, headers={'content-type': ct})
        # the malformed frames first, while the trial runs (after the agent's STOP every frame is a 409 whatever it holds)
        for what, r in (('not a JPEG', post(0, b'\x00garbage' * 50)), ('truncated JPEG', post(0, frame[:len(frame) // 3])),
                        ('wrong content type', post(0, frame, 'text/plain')), ('oversized body', post(0, b'\xff' * (3 * 1024 * 1024))),
                        ('out of order', post(5, frame)), ('unknown session', c.post('/sessions/nope/frames', params={'frame_index': 0}, content=frame,
                                                                                      headers={'content-type': 'image/jpeg'})),
                        ('empty instruction', c.post('/sessions', json={'instruction': ''})), ('ok frame 0', post(0, frame))):
            if what.startswith('ok'):
                if r.status_code != 200: rec['errors'].append(f'{what}: {r.status_code} {r.text[:200]}')
                elif not r.json()['stop']:                           # a frame after it only while the agent has not stopped
                    r1 = post(1, frame)
                    if r1.status_code != 200: rec['errors'].append(f'ok frame 1: {r1.status_code} {r1.text[:200]}')
            else: rec['rejections'].append({'request': what, 'status': r.status_code})
        c.post(f'/sessions/{sid}/end', json={'outcome': 'aborted', 'note': 'malformed-request robot'})
    Path(out).write_text(json.dumps(rec))


def free_port():
    with socket.socket() as s: s.bind(('127.0.0.1', 0)); return s.getsockname()[1]


def run(n_robots, seconds, root, world, models, tmp, ttl=3.0, auth=False):
    from route2step.deployment.trial_logs import read_trials, check_trial_log, trial_log_paths
    import secrets
    tag = f"{n_robots}{'-auth' if auth else ''}"
    token = secrets.token_urlsafe(32) if auth else None
    log_dir, port = tmp / f'logs-{tag}', free_port()
    url = f'http://127.0.0.1:{port}'
    srv = subprocess.Popen([sys.executable, '-m', 'route2step.cli', 'serve', '--profile', 'embedded', '--models', str(models),
                            '--method', 'level_separated', '--port', str(port), '--log-dir', str(log_dir), '--ttl', str(ttl), '--verdict-ttl', str(ttl),
                            '--max-steps', '150'] + ([] if auth else ['--no-auth']), cwd=root, stdout=open(tmp / f'server-{tag}.log', 'w'),
                           stderr=subprocess.STDOUT, env={**os.environ, 'ROUTE2STEP_TOKEN': token or ''})
    import httpx
    t0 = time.time()
    while True:
        try:
            if httpx.get(url + '/health', timeout=1).status_code == 200: break
        except httpx.HTTPError: pass
        if srv.poll() is not None or time.time() - t0 > 120: raise RuntimeError(f"server did not start: {(tmp / f'server-{tag}.log').read_text()[-3000:]}")
        time.sleep(0.2)
    ctx = mp.get_context('spawn')
    start = time.time(); deadline = start + seconds
    procs = [ctx.Process(target=robot, args=(i, url, str(world), deadline, str(tmp / f'r{tag}-{i}.json'), token)) for i in range(n_robots)]
    procs.append(ctx.Process(target=misbehaving, args=(url, str(world), str(tmp / f'm{tag}.json'), token)))
    for p in procs: p.start()
    for p in procs: p.join()
    wall = time.time() - start
    time.sleep(ttl + 2)                                              # the reaper closes the vanished robot's trial
    light = []                                                       # requests without inference: HTTP + token check + lookup
    with httpx.Client(base_url=url, timeout=10, headers={'Authorization': f'Bearer {token}'} if auth else {}) as c:
        for i in range(300):
            t = time.perf_counter(); c.get(f'/sessions/{i:032x}'); light.append(1000 * (time.perf_counter() - t))
    health = httpx.get(url + '/health', timeout=5, headers={'Authorization': f'Bearer {token}'} if auth else {}).json()
    srv.send_signal(signal.SIGINT); srv.wait(timeout=60)
    R = [json.loads((tmp / f'r{tag}-{i}.json').read_text()) for i in range(n_robots)]
    M = json.loads((tmp / f'm{tag}.json').read_text())
    lat = np.array([x for r in R for x in r['latencies']]); rep = np.array([x for r in R for x in r['replanned']], bool)
    logs = trial_log_paths(log_dir)
    ends = {e['session_id']: e for e in read_trials(log_dir)}
    incomplete = [p for f in logs for p in check_trial_log(f)]
    sessions = [s for r in R for s in r['sessions']]
    pct = lambda a, q: round(float(np.percentile(a, q)), 2) if len(a) else None
    return {'robots': n_robots, 'auth': auth, 'seconds': round(wall, 1), 'requests': int(len(lat)), 'requests_per_s': round(len(lat) / wall, 1),
            'latency_ms_p50': pct(lat, 50), 'latency_ms_p95': pct(lat, 95), 'latency_ms_p99': pct(lat, 99),
            'replan_latency_ms_p50': pct(lat[rep], 50), 'replan_latency_ms_p95': pct(lat[rep], 95),
            'other_latency_ms_p50': pct(lat[~rep], 50), 'replanning_rounds': int(rep.sum()),
            'lookup_requests_per_s': round(len(light) / (sum(light) / 1000), 1), 'lookup_latency_ms_p50': pct(light, 50),
            'lookup_latency_ms_p95': pct(light, 95),
            'errors': sum(len(r['errors']) for r in R) + len(M['errors']), 'error_messages': [m for r in R for m in r['errors']][:5] + M['errors'][:5],
            'expected_rejections': M['rejections'], 'rejections_all_4xx': all(400 <= x['status'] < 500 for x in M['rejections']),
            'trials_completed': sum(r['trials'] for r in R), 'trials_aborted_at_time_limit': sum(r['aborted'] for r in R),
            'trials_started': len(logs), 'trials_logged': len(ends), 'trials_logged_by_server': health['trials_logged'],
            'incomplete_logs': len(incomplete), 'incomplete_examples': incomplete[:3],
            'completed_trials_logged': all(s in ends for s in sessions),
            'abandoned_closed': ends.get(M['vanished'], {}).get('outcome') == 'abandoned',
            'unauthenticated_rejected': (all(x == 401 for x in M['unauthenticated']) and len(M['unauthenticated']) == 4) if auth else None,
            'rejects_logged': health.get('rejects_logged'),
            'outcomes': {o: sum(e['outcome'] == o for e in ends.values()) for o in ('success', 'failure', 'aborted', 'abandoned', 'interrupted')}}


if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--robots', type=int, nargs='+', default=[1, 4]); ap.add_argument('--seconds', type=float, default=60)
    args = ap.parse_args()
    from route2step.provenance import find_repo_root, write_bench
    from route2step.world.worlds import build_world
    root = find_repo_root(Path(__file__).parent)
    world = root / 'runs' / 'embedded' / 'world'
    if not (world / 'world.json').exists(): build_world(world, 'embedded', 0, progress=False)
    tmp = Path(tempfile.mkdtemp())
    models = root / 'runs' / 'embedded' / 'models'
    if all((models / m / 'final' / 'config.json').exists() for m in ('mia+S', 'mag+A')): kind = 'trained embedded checkpoints (mia+S, mag+A)'
    else:
        from route2step.data import load_split
        from route2step.modules.models import build_tiny, save_checkpoint
        sp = load_split(world / 'datasets' / 'R2R_embedded' / 'val_unseen' / 'val_unseen.json.gz')
        models = tmp / 'models'
        for s, n in ((0, 'mia+S'), (1, 'mag+A')): save_checkpoint(*build_tiny([e.instruction_text for e in sp.episodes], 'embedded', seed=s), models / n / 'final')
        kind = 'freshly initialised tiny models'
    fig = {'models': kind, 'frames': '128x96 JPEG (quality 90), resized by the server to 64x48', 'runs': []}
    for n, auth in [(n, auth) for n in args.robots for auth in (False, True)]:      # the same N without, then with the token
        r = run(n, args.seconds, root, world, models, tmp, auth=auth)
        fig['runs'].append(r)
        print(f"{n} robot(s), {'with' if auth else 'without'} token: {r['requests_per_s']} requests/s, p50 {r['latency_ms_p50']} ms, "
              f"p95 {r['latency_ms_p95']} ms (re-planning p50 {r['replan_latency_ms_p50']} ms), errors {r['errors']}, "
              f"{r['trials_logged']} trial logs, {r['incomplete_logs']} incomplete, abandoned closed {r['abandoned_closed']}; "
              f"lookups {r['lookup_requests_per_s']}/s, p50 {r['lookup_latency_ms_p50']} ms, p95 {r['lookup_latency_ms_p95']} ms", flush=True)
    path = write_bench('server', fig, out_dir=root / 'results' / 'bench',
                       goals={'errors': '0', 'incomplete_logs': '0', 'rejections_all_4xx': 'true', 'abandoned_closed': 'true',
                              'unauthenticated_rejected': 'true (runs with auth)'},
                       notes='2-core CPU; server and robots share the cores (robots render their frames)')
    print(f'-> {path}')
