#!/usr/bin/env python
"""Check what `results/` holds before it lands: no machine's paths, and every record from committed code.

Two rules, over every file under results/ (or the folders given):
1. No absolute path of a machine in a text file (.json .csv .md .tex .txt .html .svg .jsonl): a path under the
   repository's own root, the user's home, or the usual machine roots (/work /home /tmp /root /Users /mnt ...).
   Records name their inputs relative to the repository, so that they read the same on every clone.
2. Every provenance (a `code: {git_commit, git_dirty}` anywhere in a JSON file: tables' and figures'
   `*.provenance.json`, the bench records) names a commit that is clean (`git_dirty: false`) and an ancestor of HEAD:
   the numbers were made by code that is in this history, unchanged.

Exit 0 when both hold; else exit 1 and list each problem as `file: field: what`, with what to do. Used by `make test`
(target `check-results`). Never modifies anything.

    python tools/check_results.py [DIR ...]        # default: results/
"""
import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEXT = {'.json', '.jsonl', '.csv', '.md', '.tex', '.txt', '.html', '.svg', '.yaml', '.yml'}
MACHINE_ROOTS = ('work', 'home', 'tmp', 'root', 'Users', 'mnt', 'var', 'opt', 'private', 'scratch', 'data', 'nfs', 'gpfs',
                 'lustre', 'srv', 'media')


def path_pattern() -> re.Pattern:
    "Absolute paths: the repository's root, $HOME, or a usual machine root, where a path may begin (not inside a word or URL)."
    roots = {str(ROOT), str(Path.home())} | {f'/{r}/' for r in MACHINE_ROOTS}
    alts = '|'.join(re.escape(r) for r in sorted(roots, key=len, reverse=True) if r not in ('/', ''))
    return re.compile(rf'(?<![\w.:/~-])(?:{alts})[^\s"\'<>|,;)\]]*|[A-Za-z]:\\\\?Users\\\\?[^\s"\'<>|,;)\]]*')


def absolute_paths(text: str, pat: re.Pattern) -> list[str]:
    return sorted({m.group(0) for m in pat.finditer(text)})


def provenances(obj, where: str = ''):
    "Every `code` record (a dict with git_commit) in a JSON value, with where it sits."
    if isinstance(obj, dict):
        code = obj.get('code')
        if isinstance(code, dict) and 'git_commit' in code: yield (where + '.code').lstrip('.'), code
        for k, v in obj.items():
            if k != 'code': yield from provenances(v, f'{where}.{k}')
    elif isinstance(obj, list):
        for i, v in enumerate(obj): yield from provenances(v, f'{where}[{i}]')


def is_ancestor(commit: str) -> bool | None:
    "Whether `commit` is an ancestor of HEAD (None: not a git repository here)."
    try:
        r = subprocess.run(['git', 'merge-base', '--is-ancestor', commit, 'HEAD'], cwd=ROOT, capture_output=True, text=True)
    except FileNotFoundError: return None
    if r.returncode in (0, 1): return r.returncode == 0
    if 'not a git repository' in r.stderr.lower(): return None
    return False                                      # an unknown commit: not in this history


def check(dirs: list[Path]) -> list[str]:
    pat, problems, cache = path_pattern(), [], {}
    files = sorted(p for d in dirs for p in (d.rglob('*') if d.is_dir() else [d]) if p.is_file())
    for p in files:
        rel = p.relative_to(ROOT) if p.is_relative_to(ROOT) else p
        if p.suffix.lower() not in TEXT: continue
        try: text = p.read_text(encoding='utf-8')
        except UnicodeDecodeError: problems.append(f"{rel}: not UTF-8 text"); continue
        for a in absolute_paths(text, pat)[:3]:
            problems.append(f"{rel}: holds the absolute path {a!r}: write paths relative to the repository")
        if p.suffix.lower() != '.json': continue
        try: data = json.loads(text)
        except json.JSONDecodeError as e: problems.append(f"{rel}: not JSON ({e})"); continue
        for field, code in provenances(data):
            c, dirty = code.get('git_commit'), code.get('git_dirty')
            if not c: problems.append(f"{rel}: {field}.git_commit: none recorded (made outside a git checkout)"); continue
            if dirty is not False:
                problems.append(f"{rel}: {field}: made from {c[:12]} with uncommitted changes (git_dirty: {dirty}): "
                                "regenerate it from a clean commit")
            if c not in cache: cache[c] = is_ancestor(c)
            if cache[c] is False:
                problems.append(f"{rel}: {field}.git_commit: {c[:12]} is not an ancestor of HEAD: regenerate it from this history")
    return problems


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0], epilog=__doc__.split('\n\n', 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('dirs', nargs='*', type=Path, help='folders or files to check (default: results/)')
    a = ap.parse_args()
    dirs = [d if d.is_absolute() else Path.cwd() / d for d in a.dirs] or [ROOT / 'results']
    for d in dirs:
        if not d.exists(): print(f"check_results: {d} does not exist", file=sys.stderr); return 2
    problems = check(dirs)
    if problems:
        print(f"results/: {len(problems)} problem(s):\n  " + '\n  '.join(problems), file=sys.stderr)
        return 1
    n = sum(1 for d in dirs for p in (d.rglob('*') if d.is_dir() else [d]) if p.is_file())
    print(f"results ok: {n} files, no absolute paths, every provenance a clean ancestor of HEAD")
    return 0


if __name__ == '__main__':
    sys.exit(main())
