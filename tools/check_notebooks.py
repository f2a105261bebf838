#!/usr/bin/env python
"""Check that the notebooks are the source: clean, and the package is exactly what they export.

In a temporary copy of the repository it runs `nbdev_export` and `nbdev_clean` and compares the result with the
working tree. It also refuses notebooks that carry outputs or execution counts. Exit 1 with the list of files that
differ, and the command that fixes them (`make export`). Never modifies the working tree.
"""
import filecmp
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent


def tree(base: Path, sub: str) -> dict[str, Path]:
    d = base / sub
    return {str(p.relative_to(base)): p for p in d.rglob('*') if p.is_file() and '__pycache__' not in p.parts
            and '.ipynb_checkpoints' not in p.parts} if d.exists() else {}


def main() -> int:
    problems = []
    for nb in sorted((ROOT / 'nbs').rglob('*.ipynb')):
        if '.ipynb_checkpoints' in nb.parts: continue
        cells = json.loads(nb.read_text(encoding='utf-8'))['cells']
        dirty = [i for i, c in enumerate(cells) if c.get('cell_type') == 'code' and (c.get('outputs') or c.get('execution_count'))]
        if dirty: problems.append(f"{nb.relative_to(ROOT)}: cells {dirty[:5]} have outputs or execution counts")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in ('settings.ini', 'setup.py', 'README.md'):
            if (ROOT / name).exists(): shutil.copy2(ROOT / name, tmp / name)
        shutil.copytree(ROOT / 'nbs', tmp / 'nbs', ignore=shutil.ignore_patterns('.ipynb_checkpoints'))
        shutil.copytree(ROOT / 'route2step', tmp / 'route2step', ignore=shutil.ignore_patterns('__pycache__'))
        for cmd in ('nbdev_export', 'nbdev_clean'):
            r = subprocess.run([str(BIN / cmd)], cwd=tmp, capture_output=True, text=True)
            if r.returncode != 0:
                print(f"{cmd} failed:\n{r.stdout}\n{r.stderr}", file=sys.stderr); return 1
        for sub in ('route2step', 'nbs'):
            have, want = tree(ROOT, sub), tree(tmp, sub)
            for k in sorted(set(have) | set(want)):
                if k not in want: problems.append(f"{k}: not produced by the notebooks (hand-written? remove it or export it)")
                elif k not in have: problems.append(f"{k}: the notebooks export it but it is not in the tree")
                elif not filecmp.cmp(have[k], want[k], shallow=False):
                    problems.append(f"{k}: differs from what {'nbdev_export' if sub == 'route2step' else 'nbdev_clean'} produces")
    if problems:
        print("Notebooks and package are out of sync (run `make export`, then commit notebooks and package together):", file=sys.stderr)
        for p in problems: print(f"  - {p}", file=sys.stderr)
        return 1
    print(f"notebooks clean and package in sync ({len(tree(ROOT, 'route2step'))} package files)")
    return 0


if __name__ == '__main__':
    sys.exit(main())
