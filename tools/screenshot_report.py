#!/usr/bin/env python
"""A PNG screenshot of a run report page, taken by headless Chromium (Debian's `chromium`).

    python tools/screenshot_report.py runs/smoke/report/index.html results/figures/run_report.png --profile smoke

Its provenance goes beside it. Written to a temporary file and renamed, so a failed run leaves nothing behind. Exit 2 with a message when no Chromium is
installed (apt-get install chromium).
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('page'); p.add_argument('out')
    p.add_argument('--width', type=int, default=1280); p.add_argument('--height', type=int, default=1400)
    p.add_argument('--profile', help="the profile whose run the page shows (recorded in the screenshot's provenance)")
    a = p.parse_args(argv)
    page, out = Path(a.page).resolve(), Path(a.out)
    if not page.is_file(): print(f"{page}: no such page (run `route2step report RUN_DIR` first)", file=sys.stderr); return 2
    exe = next((shutil.which(n) for n in ('chromium', 'chromium-browser', 'google-chrome') if shutil.which(n)), None)
    if not exe: print("no Chromium found: apt-get install chromium", file=sys.stderr); return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f'.{out.name}.', suffix='.png', dir=out.parent); os.close(fd)
    try:
        r = subprocess.run([exe, '--headless=new', '--no-sandbox', '--disable-gpu', '--hide-scrollbars', '--force-device-scale-factor=1',
                            f'--window-size={a.width},{a.height}', f'--screenshot={tmp}', page.as_uri()],
                           capture_output=True, text=True, timeout=120)
        if r.returncode != 0 or os.path.getsize(tmp) == 0:
            print(f"chromium failed ({r.returncode}):\n{r.stderr[-2000:]}", file=sys.stderr); return 1
        os.chmod(tmp, 0o644); os.replace(tmp, out)
    finally:
        if os.path.exists(tmp): os.unlink(tmp)
    from route2step.provenance import write_provenance
    write_provenance([out], profile=a.profile, inputs=[page], parameters={'width': a.width, 'height': a.height},
                     source='tools/screenshot_report.py', notes='headless Chromium screenshot of the run report page')
    print(out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
