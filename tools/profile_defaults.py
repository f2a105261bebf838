"""Where a module reads a setting with a default of its own: every `x.get('<name>', <default>)` in a package whose
`<name>` is a field of the profile schema (at any level) and whose default is not None.

    python tools/profile_defaults.py [PACKAGE_DIR]

It reads the package with `ast` and imports only the schema (route2step.pipeline.profile). A profile's defaults live in
the schema (issue 19: defaults in one place), so what this lists should be reads of other mappings that share a field's
name (records, server replies, episode files), never of a profile section.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path


def schema_field_names() -> set[str]:
    "Every field name of the profile schema, at every level."
    from route2step.pipeline.profile import profile_schema, model_in
    out = set()
    def walk(model):
        for name, info in model.model_fields.items():
            out.add(name)
            if (sub := model_in(info.annotation)) is not None: walk(sub)
    walk(profile_schema())
    return out


def reads_with_defaults(pkg: Path, names: set[str]) -> list[str]:
    "'file:line: call' of every `.get('<name>', <not None>)` in the package's modules."
    hits = []
    for f in sorted(pkg.rglob('*.py')):
        if f.name == '_modidx.py' or '__pycache__' in f.parts: continue
        for n in ast.walk(ast.parse(f.read_text(encoding='utf-8'))):
            if (isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) and n.func.attr == 'get' and len(n.args) == 2
                    and isinstance(n.args[0], ast.Constant) and n.args[0].value in names
                    and not (isinstance(n.args[1], ast.Constant) and n.args[1].value is None)):
                hits.append(f"{f.relative_to(pkg)}:{n.lineno}: {ast.unparse(n)}")
    return hits


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    pkg = Path(args[0]) if args else Path(__file__).resolve().parent.parent / 'route2step'
    if not pkg.is_dir(): print(f"{pkg}: no package folder", file=sys.stderr); return 2
    hits = reads_with_defaults(pkg, schema_field_names())
    print('\n'.join(hits))
    print(f"{len(hits)} read(s) of a profile field's name with a default of the reader's own")
    return 0


if __name__ == '__main__':
    sys.exit(main())
