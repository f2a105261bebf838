#!/usr/bin/env python
"""Settings flow down as typed objects: no library function below `route2step/pipeline/` takes the whole profile.

../shared/DESIGN.md: the stages (`pipeline/`) read the profile and build the typed settings of the sections they use;
the functions below them take those settings, the paths they read and the objects they act on, never the profile.
This check reads every module of the package but `pipeline/`, `cli.py` and the generated `_modidx.py` and finds

- each function with a parameter named `cfg` or annotated with `Profile`;
- each call of `profile.profile_settings` (the profile's typed settings: only `pipeline/` and the CLI read them);
- each import of `route2step.pipeline` (a module below the stages never reaches back up to them);
- each file of `route2step/` over 700 lines (`_modidx.py` exempt).

What is still found is listed in `tools/check_layers_baseline.json`, with its count: the work left of the move. A found
item that the baseline does not list (a new function that takes the profile) fails the check, naming its file, line
and function; so does a baseline that lists more than is found (shrink it with --write: the count may only fall).
`--strict` fails on anything found. `make check-layers` and `make test` run it.

Run: python tools/check_layers.py [--strict] [--write] [--json]"""
from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / 'route2step'
BASELINE = Path(__file__).with_name('check_layers_baseline.json')
MAX_LINES = 700
EXEMPT = ('cli.py', '_modidx.py')


def below_pipeline(rel: str) -> bool:
    "Whether the package module at `rel` (relative to route2step/) is a library module below the stages."
    return not rel.startswith('pipeline/') and rel not in EXEMPT


def takes_profile(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> str | None:
    "The parameter of `fn` that is the profile (named `cfg`, or annotated `Profile`), else None."
    a = fn.args
    for p in a.posonlyargs + a.args + a.kwonlyargs:
        ann = ast.unparse(p.annotation) if p.annotation is not None else ''
        if p.arg == 'cfg' or 'Profile' in ann: return p.arg
    return None


def imports_pipeline(node, rel: str) -> bool:
    "Whether `node` imports from `route2step.pipeline` (absolutely, or relatively from the module at `rel`)."
    if isinstance(node, ast.Import): return any(a.name == 'route2step.pipeline' or a.name.startswith('route2step.pipeline.') for a in node.names)
    if not isinstance(node, ast.ImportFrom): return False
    if node.level == 0: name = node.module or ''
    else:
        base = rel.split('/')[:-1]
        base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
        name = '.'.join(['route2step', *base, *([node.module] if node.module else [])])
    return name == 'route2step.pipeline' or name.startswith('route2step.pipeline.') or (name == 'route2step' and any(a.name == 'pipeline' for a in node.names))


def findings(pkg: Path = PKG) -> dict[str, list[str]]:
    "{'profile_parameters': ['file:function'], 'profile_settings_calls': [...], 'pipeline_imports': [...], 'long_files': ['file']}, sorted."
    found = {'profile_parameters': [], 'profile_settings_calls': [], 'pipeline_imports': [], 'long_files': []}
    for p in sorted(pkg.rglob('*.py')):
        rel = p.relative_to(pkg).as_posix()
        text = p.read_text(encoding='utf-8')
        if rel != '_modidx.py' and len(text.splitlines()) > MAX_LINES: found['long_files'].append(rel)
        if not below_pipeline(rel): continue
        tree = ast.parse(text, filename=str(p))
        def walk(node, owner):
            for n in ast.iter_child_nodes(node):
                if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    name = f'{owner}.{n.name}' if owner else n.name
                    if takes_profile(n): found['profile_parameters'].append(f'{rel}:{name}')
                    walk(n, name)
                elif isinstance(n, ast.ClassDef): walk(n, f'{owner}.{n.name}' if owner else n.name)
                else:
                    if isinstance(n, ast.Call) and ast.unparse(n.func).split('.')[-1] == 'profile_settings':
                        found['profile_settings_calls'].append(f'{rel}:{owner or "<module>"}')
                    if imports_pipeline(n, rel): found['pipeline_imports'].append(f'{rel}:{owner or "<module>"}')
                    walk(n, owner)
        walk(tree, '')
    return {k: sorted(v) for k, v in found.items()}


def lines_of(pkg: Path, item: str) -> str:
    "`file:function` as `route2step/file:LINE function` for an error message."
    rel, _, name = item.partition(':')
    if not name: return f'{pkg.name}/{rel} ({len((pkg / rel).read_text().splitlines())} lines, the limit is {MAX_LINES})'
    tree = ast.parse((pkg / rel).read_text())
    for n in ast.walk(tree):
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.name == name.split('.')[-1]:
            return f'{pkg.name}/{rel}:{n.lineno} {name}'
    return f'{pkg.name}/{rel} {name}'


def check(found: dict, baseline: dict | None, strict: bool, pkg: Path = PKG, baseline_path: Path = BASELINE) -> list[str]:
    "The problems: what is found and not in `baseline` (everything found, `strict`), and what the baseline lists and is gone."
    problems = []
    what = {'profile_parameters': 'takes the profile (a `cfg` / `Profile` parameter) below pipeline/',
            'profile_settings_calls': 'calls profile.profile_settings outside pipeline/ and the CLI',
            'pipeline_imports': 'imports route2step.pipeline from below it',
            'long_files': 'is over 700 lines'}
    for k, items in found.items():
        allowed = [] if strict or baseline is None else baseline.get(k, [])
        rest = list(allowed)
        for it in items:
            if it in rest: rest.remove(it)
            else: problems.append(f'{lines_of(pkg, it)}: {what[k]}')
        for it in rest:
            problems.append(f'{baseline_path}: {k} lists {it}, which is no longer found: '
                            'run `python tools/check_layers.py --write` (the count only falls)')
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0], epilog='See the module docstring (python tools/check_layers.py --help).')
    ap.add_argument('--strict', action='store_true', help='fail on anything found, whatever the baseline lists (the gate: 0)')
    ap.add_argument('--write', action='store_true', help='rewrite the baseline to what is found, if that is no more than it lists')
    ap.add_argument('--json', action='store_true', help='print the findings as JSON')
    ap.add_argument('--package', type=Path, default=PKG, help='the package folder (default: route2step/)')
    ap.add_argument('--baseline', type=Path, default=BASELINE, help='the baseline file (default: tools/check_layers_baseline.json)')
    a = ap.parse_args(argv)
    found = findings(a.package)
    shown = lambda p: p.relative_to(ROOT) if p.resolve().is_relative_to(ROOT) else p
    counts = {k: len(v) for k, v in found.items()}
    if a.json: print(json.dumps({'counts': counts, **found}, indent=1))
    baseline = json.loads(a.baseline.read_text()) if a.baseline.exists() else None
    if a.write:
        new = [f'{lines_of(a.package, it)}: new' for k, v in found.items() for it in v if baseline is not None and it not in baseline.get(k, [])]
        if new:
            print('check_layers: not written: the baseline may only shrink; new findings:\n  ' + '\n  '.join(new), file=sys.stderr)
            return 1
        a.baseline.write_text(json.dumps({'counts': counts, **found}, indent=1) + '\n')
        print(f'check_layers: wrote {shown(a.baseline)} ({counts})')
        return 0
    problems = check(found, baseline, a.strict, a.package, shown(a.baseline))
    print(f"check_layers: {counts['profile_parameters']} function(s) below pipeline/ take the profile, "
          f"{counts['profile_settings_calls']} profile_settings call(s) outside pipeline/ and the CLI, "
          f"{counts['pipeline_imports']} import(s) of pipeline/ from below it, "
          f"{counts['long_files']} file(s) over {MAX_LINES} lines" + ('' if a.strict else f' (the baseline: {shown(a.baseline)})'))
    for p in problems: print(f'  {p}', file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
