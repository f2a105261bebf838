#!/usr/bin/env python
"""Mutation check of the scoring and labelling code: does some test fail when a rule is broken?

tools/mutants.yaml lists hand-made faults ("mutants"), each breaking one stated rule of the metrics, E-SPA, the
corrective-rollout labelling, the reply parsers or the expert STOP label. For each mutant this script

  1. copies the repository's working tree (tracked and untracked-but-not-ignored files, as they are now; no .git,
     .venv, runs/ or results/) into a fresh temporary directory,
  2. replaces the mutant's `old` snippet by `new` in the code cells of its notebook AND in the module that notebook
     exports (it stops with an error when `old` does not occur exactly once in each, or sits in a cell that is not
     exported: faults go in library code, never in a test),
  3. runs the mutant's `tests` there, in order, with PYTHONPATH=<copy> (so `import route2step` is the copy's package,
     not the editable install; checked) and ROUTE2STEP_NO_SKIP=1: pytest node ids or files under tests/ through
     `python -m pytest -x -q -p no:cacheprovider`, notebooks through `nbdev_test --path <copy>/nbs/X.ipynb`. The
     conformance files are looked for where the real repository's tests find them (ROUTE2STEP_CONFORMANCE_DATA, else
     ../shared/data beside the repository).

A mutant is killed when one of its tests fails (the first failing pytest node, or the notebook and its failing
assertion, is recorded as `killed_by`), or when it runs past the per-mutant timeout (recorded as a timeout). A mutant
that survives is a rule no test holds. Before the mutants the same tests run once on the unmutated copy: they must pass.

Results go to results/bench/mutation.json, rewritten after every mutant: {generated_by, commit, clean, code: {git_commit, git_dirty} (the provenance tools/check_results.py reads), mutants: [{id,
rule, killed, killed_by, seconds, ...}], killed, total, score, survivors}. With --resume a mutant already recorded for
the same definition (id, rule, snippets and tests, hashed) is not run again.

Examples:
  python tools/mutation_check.py                 # baseline, then every mutant (make mutation)
  python tools/mutation_check.py --list          # the mutants, their rules and tests; validates the snippets
  python tools/mutation_check.py --only rollout_horizon_is_ceil --keep
  python tools/mutation_check.py --resume        # after an interruption: only what is not recorded yet
Run it under `nice` on a shared machine; it runs one test process at a time.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
MUTANTS = ROOT / 'tools' / 'mutants.yaml'
OUT = ROOT / 'results' / 'bench' / 'mutation.json'
EXCLUDE = ('results/', 'runs/', '.venv/', 'venv/')
FIELDS = ('id', 'rule', 'notebook', 'module', 'old', 'new', 'tests')


class MutantError(RuntimeError):
    "A mutant definition that cannot be applied (the message says which and why)."


# ---------------------------------------------------------------- mutant definitions

def load_mutants(path: Path = MUTANTS) -> list[dict]:
    import yaml
    ms = yaml.safe_load(path.read_text(encoding='utf-8'))
    if not isinstance(ms, list) or not ms: raise MutantError(f"{path}: expected a non-empty list of mutants")
    seen = set()
    for i, m in enumerate(ms):
        missing = [k for k in FIELDS if k not in m]
        if missing: raise MutantError(f"{path}: mutant #{i} ({m.get('id')}) lacks {missing}")
        if m['id'] in seen: raise MutantError(f"{path}: duplicate mutant id {m['id']!r}")
        seen.add(m['id'])
        if m['old'] == m['new']: raise MutantError(f"mutant {m['id']}: `new` equals `old`")
        if not isinstance(m['tests'], list) or not m['tests']: raise MutantError(f"mutant {m['id']}: `tests` must be a non-empty list")
        for t in m['tests']:
            if not (t.startswith('tests/') or (t.startswith('nbs/') and t.endswith('.ipynb'))):
                raise MutantError(f"mutant {m['id']}: test {t!r} is neither a pytest node under tests/ nor a notebook nbs/*.ipynb")
    return ms


def definition_hash(m: dict) -> str:
    return hashlib.sha256(json.dumps({k: m[k] for k in FIELDS}, sort_keys=True).encode()).hexdigest()[:16]


def _code_cells(nb: dict) -> list[dict]:
    return [c for c in nb['cells'] if c.get('cell_type') == 'code']


def _src(cell: dict) -> str:
    s = cell['source']
    return ''.join(s) if isinstance(s, list) else s


def apply_mutant(m: dict, base: Path) -> None:
    "Replace `old` by `new` in the notebook's code cells and in the module under `base` (each must hold `old` exactly once)."
    nb_path, mod_path = base / m['notebook'], base / m['module']
    for p in (nb_path, mod_path):
        if not p.is_file(): raise MutantError(f"mutant {m['id']}: {p.relative_to(base)} does not exist")
    nb = json.loads(nb_path.read_text(encoding='utf-8'))
    hits = [(c, _src(c).count(m['old'])) for c in _code_cells(nb)]
    n_nb = sum(n for _, n in hits)
    text = mod_path.read_text(encoding='utf-8')
    n_mod = text.count(m['old'])
    if n_nb != 1 or n_mod != 1:
        raise MutantError(f"mutant {m['id']}: `old` must occur exactly once in the code cells of {m['notebook']} and once in "
                          f"{m['module']}; found {n_nb} and {n_mod} times: {m['old']!r}")
    cell = next(c for c, n in hits if n)
    if not re.match(r'\s*#\|\s*export', _src(cell)):
        raise MutantError(f"mutant {m['id']}: `old` is in a code cell of {m['notebook']} that is not exported (`#| export`): "
                          f"a fault goes in the library code, not in a test")
    new_src = _src(cell).replace(m['old'], m['new'])
    cell['source'] = new_src.splitlines(keepends=True) if isinstance(cell['source'], list) else new_src
    nb_path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + '\n', encoding='utf-8')
    mod_path.write_text(text.replace(m['old'], m['new']), encoding='utf-8')


# ---------------------------------------------------------------- the copy and its environment

def working_tree_files() -> list[str]:
    "Tracked files and untracked ones git does not ignore, as they are in the working tree (deleted ones left out)."
    out = subprocess.run(['git', 'ls-files', '-z', '--cached', '--others', '--exclude-standard'], cwd=ROOT,
                         capture_output=True, check=True).stdout.decode().split('\0')
    return sorted({f for f in out if f and not f.startswith(EXCLUDE) and (ROOT / f).is_file()})


def make_copy(files: list[str], parent: Path) -> Path:
    dst = parent / 'repo'
    for f in files:
        (dst / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, dst / f)
    return dst


def test_env(copy: Path) -> dict:
    env = dict(os.environ)
    env['PYTHONPATH'] = str(copy) + (os.pathsep + env['PYTHONPATH'] if env.get('PYTHONPATH') else '')
    env['ROUTE2STEP_NO_SKIP'] = '1'
    # the copy's tests look for the conformance files beside the repository (tests/conftest.py): point them at the real one
    env.setdefault('ROUTE2STEP_CONFORMANCE_DATA', str((ROOT.parent / 'shared' / 'data').resolve()))
    env['PYTHONDONTWRITEBYTECODE'] = '1'
    env['COLUMNS'] = '300'                                  # pytest's short summary keeps the assertion message
    env.pop('PYTEST_ADDOPTS', None)
    return env


def check_import(copy: Path, modules: list[str]) -> None:
    "`import route2step` (and each mutated module) must resolve to the copy, not to the editable install."
    mods = sorted({m[:-3].replace('/', '.') for m in modules})
    code = "import importlib, json, route2step; print(json.dumps([route2step.__file__] + [importlib.import_module(m).__file__ for m in %r]))" % mods
    r = subprocess.run([sys.executable, '-c', code], cwd=copy, env=test_env(copy), capture_output=True, text=True, timeout=300)
    if r.returncode != 0: raise MutantError(f"importing route2step in the copy failed:\n{r.stderr[-2000:]}")
    files = json.loads(r.stdout.strip().splitlines()[-1])
    bad = [f for f in files if not Path(f).resolve().is_relative_to(copy.resolve())]
    if bad: raise MutantError(f"route2step resolves outside the copy {copy}: {bad} (sys.path precedence)")
    return files[0]


# ---------------------------------------------------------------- running tests

def _run(cmd: list[str], cwd: Path, env: dict, timeout: float) -> tuple[int | None, str]:
    "(returncode, combined output); returncode None when it ran past `timeout` (its whole process group is killed)."
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=max(1.0, timeout))
        return p.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        return None, out
    except BaseException:                                   # interrupted: take the test process (its own session) along
        try: os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError: pass
        raise


_ANSI = re.compile(r'\x1b\[[0-9;]*m')


def scrub(text: str, copy: Path | None = None) -> str:
    "`text` without this machine's paths (results/ holds none: tools/check_results.py): the copy, the repository, $HOME."
    for p, name in ((copy, '<copy>'), (copy.parent if copy else None, '<tmp>'), (ROOT, '<repo>'), (Path.home(), '~')):
        if p is not None: text = text.replace(str(p), name)
    return re.sub(r'/tmp/[^\s:"\']*', '<tmp>', text)


def _rel(p: str | Path) -> str:
    p = Path(p)
    return str(p.relative_to(ROOT)) if p.is_absolute() and p.is_relative_to(ROOT) else scrub(str(p))


def pytest_failure(out: str, rc: int) -> str:
    "The first failing node (and its message) from pytest's short summary, or what made the run fail."
    out = _ANSI.sub('', out)
    for line in out.splitlines():
        if line.startswith(('FAILED ', 'ERROR ')): return line.split(' ', 1)[1].strip()[:400]
    m = re.search(r'ROUTE2STEP_NO_SKIP: .*', out)
    if m: return m.group(0)[:400]
    tail = [l for l in out.strip().splitlines() if l.strip()][-3:]
    return f"pytest exit {rc}: " + ' | '.join(tail)[:400]


def notebook_failure(nb: str, out: str) -> str:
    "The notebook, the source line that failed and the exception, from nbdev_test's traceback."
    out = _ANSI.sub('', out)
    lines = out.splitlines()
    cells = re.findall(r'While Executing Cell #(\d+)', out)
    where = f"cell #{cells[-1]}" if cells else ''
    frames = [i for i, l in enumerate(lines) if re.match(r'\s*File "<ipython-input-[^"]*>", line \d+', l)]
    if frames:                                            # the innermost frame in the notebook's own code: the failing line
        i = frames[-1]
        where += ' line ' + re.search(r'line (\d+)', lines[i]).group(1)
        if i + 1 < len(lines): where += f": {lines[i + 1].strip()}"
    exc_at = [i for i, l in enumerate(lines) if re.match(r'^[A-Za-z_][\w.]*(Error|Exception|Failure|Group)\b', l)
              and not l.startswith('nbdev Tests Failed')]
    exc = ''
    if exc_at:
        i = exc_at[-1]
        tail = [l.strip() for l in lines[i + 1:i + 4] if l.strip() and not l.startswith('nbdev Tests Failed') and not l.startswith('===')]
        exc = ' | '.join([lines[i].strip()] + tail[:2])
    return ' '.join(x for x in (nb + ':', where, '->' if exc else '', exc) if x)[:400]


def run_tests(tests: list[str], copy: Path, deadline: float, stop_on_kill: bool = True) -> tuple[list[str], list[dict]]:
    "Run `tests` in `copy` in order (consecutive pytest nodes in one pytest call); returns (failures, per-call log)."
    env = test_env(copy)
    groups: list[tuple[str, list[str]]] = []
    for t in tests:
        kind = 'nb' if t.startswith('nbs/') else 'py'
        if kind == 'py' and groups and groups[-1][0] == 'py': groups[-1][1].append(t)
        else: groups.append((kind, [t]))
    failures, log = [], []
    for kind, items in groups:
        left = deadline - time.monotonic()
        if left <= 0: failures.append('timeout'); break
        t0 = time.monotonic()
        if kind == 'py':
            cmd = [sys.executable, '-m', 'pytest', '-x', '-q', '-rfE', '-p', 'no:cacheprovider', *items]
        else:
            if not (copy / items[0]).is_file(): raise MutantError(f"test notebook {items[0]} does not exist")
            cmd = [str(BIN / 'nbdev_test'), '--path', str(copy / items[0])]
        rc, out = _run(cmd, copy, env, left)
        if kind == 'py' and rc in (4, 5):                   # a usage error (a node that does not exist) or nothing collected
            raise MutantError(f"pytest could not run {items} (exit {rc}: {'usage error, e.g. a test that does not exist' if rc == 4 else 'no tests collected'}):\n"
                              + _ANSI.sub('', out)[-1500:])
        dt = time.monotonic() - t0
        log.append({'tests': items, 'rc': rc, 'seconds': round(dt, 1)})
        if rc is None: failures.append(f"timeout: {' '.join(items)} ran past the per-mutant limit"); break
        if rc != 0 or (kind == 'nb' and 'Success.' not in out):
            failures.append(scrub(pytest_failure(out, rc) if kind == 'py' else notebook_failure(items[0], out), copy))
            log[-1]['output_tail'] = _ANSI.sub('', out)[-3000:]
            if stop_on_kill: break
    return failures, log


# ---------------------------------------------------------------- results file

def git_state() -> tuple[str, bool]:
    head = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(['git', 'status', '--porcelain'], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    return head, not dirty


def summarise(doc: dict, mutants: list[dict]) -> dict:
    order = {m['id']: i for i, m in enumerate(mutants)}
    rs = sorted([r for r in doc['mutants'] if r['id'] in order], key=lambda r: order[r['id']])
    doc['mutants'] = rs
    doc['killed'] = sum(r['killed'] for r in rs)
    doc['total'] = len(rs)
    doc['defined'] = len(mutants)
    doc['score'] = round(doc['killed'] / doc['total'], 4) if rs else None
    doc['survivors'] = [r['id'] for r in rs if not r['killed']]
    doc['seconds_mutants'] = round(sum(r['seconds'] for r in rs), 1)
    doc['not_run'] = [m['id'] for m in mutants if m['id'] not in {r['id'] for r in rs}]
    return doc


def write_doc(path: Path, doc: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(doc, indent=1, ensure_ascii=False) + '\n', encoding='utf-8')
    tmp.replace(path)


def _utc() -> str:
    import datetime as dt
    return dt.datetime.now(dt.timezone.utc).isoformat(timespec='seconds')


def _machine() -> dict:
    try:
        from route2step.provenance import machine_info
        info = machine_info()
    except Exception:                                       # the record without it rather than no record
        info = {'cpus': os.cpu_count()}
    try: info['loadavg_at_start'] = [round(x, 2) for x in os.getloadavg()]
    except OSError: pass
    return info


# ---------------------------------------------------------------- main

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--mutants', type=Path, default=MUTANTS, help='the mutant list (default: tools/mutants.yaml)')
    ap.add_argument('--out', type=Path, default=OUT, help='the results file (default: results/bench/mutation.json)')
    ap.add_argument('--list', action='store_true', help='list the mutants (id, rule, tests) and check that each applies; run nothing')
    ap.add_argument('--only', action='append', metavar='ID', help='run only this mutant (repeatable); other records in --out are kept')
    ap.add_argument('--resume', action='store_true', help='skip mutants already recorded in --out for the same definition')
    ap.add_argument('--timeout', type=float, default=600.0, help='seconds per mutant, all its tests together; past it the mutant counts as killed by timeout (default 600)')
    ap.add_argument('--all-tests', action='store_true', help="run all of a mutant's tests even after one has failed (records every killer)")
    ap.add_argument('--drop-tests', action='append', default=[], metavar='PREFIX',
                    help="leave out the tests starting with PREFIX (e.g. tests/test_scoring_rules.py, to see what the rest of the suite kills); "
                         "use with --out elsewhere")
    ap.add_argument('--no-baseline', action='store_true', help='skip the unmutated run of the tests (for quick iterations only)')
    ap.add_argument('--keep', action='store_true', help='keep the temporary copies (their paths are printed)')
    ap.add_argument('--note', help='a note stored in the results file (e.g. what else loaded the machine)')
    a = ap.parse_args(argv)

    mutants = load_mutants(a.mutants)
    if a.drop_tests and a.out.resolve() == OUT.resolve():
        ap.error("--drop-tests measures a reduced suite: write it elsewhere with --out (results/bench/mutation.json is the full check)")
    if a.drop_tests:
        for m in mutants:
            m['tests'] = [t for t in m['tests'] if not t.startswith(tuple(a.drop_tests))]
        mutants = [m for m in mutants if m['tests']]
    if a.only:
        unknown = sorted(set(a.only) - {m['id'] for m in mutants})
        if unknown: ap.error(f"unknown mutant id(s): {unknown}")
    files = working_tree_files()

    # every mutant must apply to the working tree as it is (checked on a copy of just the two files)
    with tempfile.TemporaryDirectory(prefix='mutants-check-') as tmp:
        for m in mutants:
            for f in (m['notebook'], m['module']):
                (Path(tmp) / m['id'] / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / f, Path(tmp) / m['id'] / f)
            apply_mutant(m, Path(tmp) / m['id'])
    if a.list:
        for m in mutants:
            print(f"{m['id']}\n    rule:  {m['rule']}\n    where: {m['module']} (from {m['notebook']})\n"
                  f"    fault: {m['old']!r}\n       ->  {m['new']!r}\n    tests: {', '.join(m['tests'])}")
        print(f"{len(mutants)} mutants; every snippet occurs exactly once in its notebook's code cells and in its module")
        return 0

    todo = [m for m in mutants if not a.only or m['id'] in a.only]
    head, clean = git_state()
    doc = {'mutants': []}
    if a.out.exists() and (a.resume or a.only):
        doc = json.loads(a.out.read_text(encoding='utf-8'))
    done = {(r['id'], r.get('definition')) for r in doc['mutants']} if a.resume else set()
    todo = [m for m in todo if (m['id'], definition_hash(m)) not in done]
    doc.update({'generated_by': 'tools/mutation_check.py',
                'command': scrub(' '.join(['python', 'tools/mutation_check.py', *(argv if argv is not None else sys.argv[1:])])),
                'commit': head, 'clean': clean, 'code': {'git_commit': head, 'git_dirty': not clean}, 'mutants_file': _rel(a.mutants.resolve()),
                'timeout_s': a.timeout, 'python': _rel(sys.executable), 'started_utc': _utc(), 'machine': _machine()})
    if a.note: doc['notes'] = a.note
    doc.pop('tree_note', None)
    if not clean:
        doc['tree_note'] = 'the working tree had uncommitted changes: the copies are of the working tree, not of the commit'
    t_start = time.monotonic()
    print(f"mutation check: {len(todo)} mutant(s) to run ({len(mutants)} defined); commit {head[:10]}{'' if clean else ' + uncommitted changes'}")

    if not a.no_baseline and todo:
        tests = list(dict.fromkeys(t for m in todo for t in m['tests']))
        tests = [t for t in tests if t.startswith('tests/')] + [t for t in tests if t.startswith('nbs/')]   # one pytest call
        with tempfile.TemporaryDirectory(prefix='mutation-baseline-') as tmp:
            copy = make_copy(files, Path(tmp))
            where = check_import(copy, sorted({m['module'] for m in todo}))
            print(f"baseline: route2step imports from {where}; running {len(tests)} test entries unmutated ...", flush=True)
            t0 = time.monotonic()
            fails, log = run_tests(tests, copy, time.monotonic() + max(a.timeout, 60.0 * len(tests)), stop_on_kill=False)
            dt = time.monotonic() - t0
            if fails:
                print(f"baseline FAILED ({dt:.0f} s): the unmutated tests must pass before mutants mean anything:", file=sys.stderr)
                for f in fails: print(f"  - {f}", file=sys.stderr)
                for l in log:
                    if 'output_tail' in l: print(l['output_tail'][-1500:], file=sys.stderr)
                return 2
            doc['baseline'] = {'passed': True, 'seconds': round(dt, 1), 'tests': tests, 'route2step_file_in_copy': str(Path(where).relative_to(copy))}
            print(f"baseline: all pass ({dt:.0f} s)", flush=True)

    for i, m in enumerate(todo, 1):
        t0 = time.monotonic()
        tmp = Path(tempfile.mkdtemp(prefix=f"mutant-{m['id']}-"))
        try:
            copy = make_copy(files, tmp)
            apply_mutant(m, copy)
            check_import(copy, [m['module']])
            fails, log = run_tests(m['tests'], copy, t0 + a.timeout, stop_on_kill=not a.all_tests)
        finally:
            if a.keep: print(f"    kept {tmp}")
            else: shutil.rmtree(tmp, ignore_errors=True)
        dt = time.monotonic() - t0
        killed = bool(fails)
        rec = {'id': m['id'], 'rule': m['rule'], 'killed': killed, 'killed_by': fails[0] if fails else None,
               'seconds': round(dt, 1), 'timed_out': bool(fails) and fails[0].startswith('timeout'),
               'notebook': m['notebook'], 'module': m['module'], 'tests': m['tests'], 'definition': definition_hash(m),
               'runs': [{k: v for k, v in l.items() if k != 'output_tail'} for l in log]}
        if a.all_tests: rec['all_killers'] = fails
        doc['mutants'] = [r for r in doc['mutants'] if r['id'] != m['id']] + [rec]
        doc['seconds_this_run'] = round(time.monotonic() - t_start, 1)
        write_doc(a.out, summarise(doc, mutants))
        status = f"KILLED by {fails[0]}" if killed else 'SURVIVED'
        print(f"[{i}/{len(todo)}] {m['id']}: {status} ({dt:.1f} s)", flush=True)

    doc['seconds_this_run'] = round(time.monotonic() - t_start, 1)
    doc['finished_utc'] = _utc()
    doc = summarise(doc, mutants)
    write_doc(a.out, doc)
    print(f"score: {doc['killed']}/{doc['total']} killed ({100 * (doc['score'] or 0):.0f}%); survivors: {doc['survivors'] or 'none'}; "
          f"{time.monotonic() - t_start:.0f} s; written {a.out}")
    return 0


if __name__ == '__main__':
    try: sys.exit(main())
    except MutantError as e:
        print(f"mutation_check: {e}", file=sys.stderr); sys.exit(2)
