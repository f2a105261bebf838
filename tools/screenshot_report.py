#!/usr/bin/env python
"""A PNG screenshot of a run report page, taken in headless Chromium (Debian's `chromium` and `chromium-driver`, driven by selenium).

    python tools/screenshot_report.py runs/embedded/report/index.html results/figures/run_report.png --profile embedded \\
        --play level_separated:1 --step 40 --table paired --top --height 1350

With --play METHOD:EPISODE (or --play first: the first video link of the episodes table) the episode's video is opened
in the page's player and held at step --step, and the shot is of the player with the rows around it (--top: from the top of the page, the player below);
without it, the top of the page. Its provenance goes beside it. Written to a temporary file and renamed, so a failed run leaves nothing
behind. Exit 2 with a message when no browser is installed (apt-get install chromium chromium-driver).
"""
import argparse
import os
import sys
import tempfile
import time
from pathlib import Path


def browser(width: int, height: int):
    "The report's headless Chromium (route2step.navigation.run_report.headless_chromium), or SystemExit(2) naming what to install."
    from route2step.navigation.run_report import headless_chromium
    try: return headless_chromium(width, height)
    except (ImportError, FileNotFoundError) as e: raise SystemExit(str(e)) from None


TABLES = {'episodes': '#episodes a.vid', 'paired': 'section.pair:not([hidden]) a.vid'}


def open_player(b, play: str, step: int, top: bool = False, table: str = 'episodes') -> str:
    "Click the video link `play` names (METHOD:EPISODE, or 'first') in `table` and hold the player at `step`; the link's title."
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
    links = b.find_elements(By.CSS_SELECTOR, TABLES[table])
    if play != 'first':
        method, sep, episode = play.partition(':')
        if not sep: raise SystemExit(f"--play must be METHOD:EPISODE or first, got {play!r}")
        links = [a for a in links if a.get_attribute('data-title') == f"{method} · episode {episode}"]   # compared, not put in a selector
    if not links: raise SystemExit(f"--play {play}: the {table} table has no such video link")
    a = links[0]; title = a.get_attribute('data-title')
    b.execute_script("arguments[0].scrollIntoView({block: 'center'});", a); a.click()
    WebDriverWait(b, 30).until(lambda x: x.execute_script("return document.querySelector('#player video').readyState") >= 2)
    b.execute_script("var v = document.querySelector('#player video'); v.pause();")
    frames = int(b.execute_script("return parseInt(document.getElementById('player-seek').max, 10)")) + 1
    k = min(step, frames - 1)
    b.execute_script("var s = document.getElementById('player-seek'); s.value = arguments[0]; s.dispatchEvent(new Event('input'));", k)
    WebDriverWait(b, 30).until(lambda x: x.execute_script("var v = document.querySelector('#player video'); return !v.seeking && v.readyState >= 2"))
    if top: b.execute_script("window.scrollTo(0, 0);")                 # the page's head (the run folder) and the player below
    else: b.execute_script("document.getElementById('player-row').scrollIntoView({block: 'end'}); window.scrollBy(0, 16);")
    time.sleep(0.5)
    return f"{title}, step {k}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('page'); p.add_argument('out')
    p.add_argument('--width', type=int, default=1280); p.add_argument('--height', type=int, default=1000)
    p.add_argument('--play', metavar='METHOD:EPISODE', help="open this episode's video in the player (or 'first')")
    p.add_argument('--step', type=int, default=0, help='the step the player is held at (default 0)')
    p.add_argument('--table', choices=sorted(TABLES), default='episodes',
                   help="the table whose link --play clicks: episodes (default) or paired (the paired comparison shown first, near the top)")
    p.add_argument('--top', action='store_true', help='with --play: shoot from the top of the page (make --height tall enough to hold the player)')
    p.add_argument('--profile', help="the profile whose run the page shows (recorded in the screenshot's provenance)")
    a = p.parse_args(argv)
    page, out = Path(a.page).resolve(), Path(a.out)
    if not page.is_file(): print(f"{page}: no such page (run `route2step report RUN_DIR` first)", file=sys.stderr); return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f'.{out.name}.', suffix='.png', dir=out.parent); os.close(fd)
    shown = 'the top of the page'
    try:
        b = browser(a.width, a.height)
        try:
            b.get(page.as_uri())
            if a.play: shown = 'the player open on ' + open_player(b, a.play, a.step, a.top, a.table) + (', from the top of the page' if a.top else '')
            if not b.save_screenshot(tmp) or os.path.getsize(tmp) == 0: print("chromium wrote no screenshot", file=sys.stderr); return 1
        finally:
            b.quit()
        os.chmod(tmp, 0o644); os.replace(tmp, out)
    finally:
        if os.path.exists(tmp): os.unlink(tmp)
    from route2step.provenance import write_provenance
    write_provenance([out], profile=a.profile, inputs=[page], parameters={'width': a.width, 'height': a.height, 'play': a.play, 'step': a.step, 'top': a.top, 'table': a.table},
                     source='tools/screenshot_report.py', notes=f'headless Chromium screenshot of the run report page: {shown}')
    print(f"{out}: {shown}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
