"""The package's module map: each module of route2step/ with its lines and the route2step modules it imports (at the top
and inside functions), the private names imported across modules, and the import cycles among the modules.

    python tools/module_map.py [PACKAGE_DIR] [--json]

It reads the generated package (route2step/ by default) with `ast`; nothing is imported. Used to show how the package's
layout changes (issue 19: a package whose layout shows the method).
"""
from __future__ import annotations

import ast
import json
import sys
from pathlib import Path


def module_imports(path: Path, package: str, name: str, known: set[str]) -> dict:
    """{'top': {module}, 'inner': {module: count}, 'private': [(module, name)]} of module `name` (dotted, below the
    package: 'world.sim') read from `path`; relative imports are resolved against its package, and `from pkg import
    mod` counts as an import of module `pkg.mod`."""
    tree = ast.parse(path.read_text(encoding='utf-8'))
    top, inner, private = set(), {}, []
    def targets(node):
        "[(module, imported name or None)] of one import statement, modules of this package only."
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split('.')[:-node.level] if path.name != '__init__.py' else name.split('.')[:len(name.split('.')) - node.level + 1]
                mod = '.'.join(base + ([node.module] if node.module else []))
            elif node.module and (node.module == package or node.module.startswith(package + '.')):
                mod = node.module[len(package) + 1:]
            else: return []
            out = []
            for a in node.names:
                sub = f"{mod}.{a.name}" if mod else a.name
                if sub in known: out.append((sub, None))
                elif mod in known: out.append((mod, a.name))
            return out
        if isinstance(node, ast.Import):
            return [(a.name[len(package) + 1:], None) for a in node.names if a.name[len(package) + 1:] in known]
        return []
    for node in ast.walk(tree):
        hits = targets(node)
        if not hits: continue
        at_top = node in tree.body
        for m in dict.fromkeys(m for m, _ in hits):       # one import statement counts once per module it reads
            if at_top: top.add(m)
            else: inner[m] = inner.get(m, 0) + 1
        private += [(m, n) for m, n in hits if n and n.startswith('_') and not n.startswith('__')]
    return {'top': top, 'inner': inner, 'private': private}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    "The strongly connected components of more than one module (Tarjan), each sorted."
    index, low, stack, on, out, i = {}, {}, [], set(), [], [0]
    def visit(v):
        index[v] = low[v] = i[0]; i[0] += 1; stack.append(v); on.add(v)
        for w in graph.get(v, ()):
            if w not in graph: continue
            if w not in index: visit(w); low[v] = min(low[v], low[w])
            elif w in on: low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop(); on.discard(w); comp.append(w)
                if w == v: break
            if len(comp) > 1: out.append(sorted(comp))
    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index: visit(v)
    return sorted(out)


def module_map(pkg: Path) -> dict:
    package = pkg.name
    mods = {}
    files = {str(f.relative_to(pkg).with_suffix('')).replace('/', '.'): f for f in sorted(pkg.rglob('*.py'))
             if f.name not in ('__init__.py', '_modidx.py') and '__pycache__' not in f.parts}
    for name, f in files.items():
        imp = module_imports(f, package, name, set(files))
        mods[name] = {'lines': len(f.read_text(encoding='utf-8').splitlines()), 'imports_top': sorted(imp['top'] - {name}),
                      'imports_inner': {k: v for k, v in sorted(imp['inner'].items()) if k != name},
                      'private_imports': [f"{m}.{n}" for m, n in imp['private']]}
    graph = {m: set(d['imports_top']) | set(d['imports_inner']) for m, d in mods.items()}
    return {'modules': mods, 'totals': {'modules': len(mods), 'lines': sum(d['lines'] for d in mods.values()),
            'cross_module_imports_top': sum(len(d['imports_top']) for d in mods.values()),
            'cross_module_imports_inner': sum(sum(d['imports_inner'].values()) for d in mods.values()),
            'private_imports': sum(len(d['private_imports']) for d in mods.values())},
            'cycles': cycles(graph)}


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    as_json = '--json' in args
    args = [a for a in args if a != '--json']
    pkg = Path(args[0]) if args else Path(__file__).resolve().parent.parent / 'route2step'
    if not pkg.is_dir(): print(f"{pkg}: no package folder", file=sys.stderr); return 2
    m = module_map(pkg)
    if as_json: print(json.dumps(m, indent=1)); return 0
    print(f"{'module':<22} {'lines':>6}  {'top':>4} {'inner':>6}  private imports")
    for name, d in m['modules'].items():
        print(f"{name:<22} {d['lines']:>6}  {len(d['imports_top']):>4} {sum(d['imports_inner'].values()):>6}  {', '.join(d['private_imports'])}")
    t = m['totals']
    print(f"\n{t['modules']} modules, {t['lines']} lines; imports between modules: {t['cross_module_imports_top']} at the top, "
          f"{t['cross_module_imports_inner']} inside functions; {t['private_imports']} private names imported across modules")
    print("import cycles (modules that import each other, directly or not): " + ('; '.join(' <-> '.join(c) for c in m['cycles']) or 'none'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
