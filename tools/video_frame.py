#!/usr/bin/env python
"""One frame of an episode video as a PNG, with its provenance beside it.

    python tools/video_frame.py runs/embedded/videos/level_separated/57.mp4 results/figures/episode_video_frame.png --step 12 --profile embedded

The frame is decoded from the MP4 (imageio's ffmpeg, the `video` extra) exactly as a player shows it; --step is the
recorded pose (0: the start; past the last, the last). Written to a temporary file and renamed.
"""
import argparse
import json
import os
import sys
import tempfile
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('video'); p.add_argument('out')
    p.add_argument('--step', type=int, default=0, help='the frame (recorded pose) to write, from 0 (default 0)')
    p.add_argument('--profile', help="the profile whose run the video is of (recorded in the provenance)")
    a = p.parse_args(argv)
    video, out = Path(a.video), Path(a.out)
    if not video.is_file(): print(f"{video}: no such video (route2step video RECORDS --episode ID writes one)", file=sys.stderr); return 2
    from PIL import Image
    from route2step.navigation.video import imageio_module
    iio = imageio_module()
    frames = iio.mimread(video, format='FFMPEG', memtest=False)
    k = max(0, min(a.step, len(frames) - 1))
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f'.{out.name}.', suffix='.png', dir=out.parent); os.close(fd)
    try:
        Image.fromarray(frames[k]).save(tmp, format='PNG')
        os.chmod(tmp, 0o644); os.replace(tmp, out)
    finally:
        if os.path.exists(tmp): os.unlink(tmp)
    side = video.with_suffix('.json')
    meta = json.loads(side.read_text()) if side.is_file() else {}
    from route2step.provenance import write_provenance
    write_provenance([out], profile=a.profile, inputs=[video], parameters={'step': k, 'frames': len(frames)},
                     source='tools/video_frame.py',
                     notes=f"frame {k} of {len(frames)} of the video of {meta.get('method', '?')} on episode {meta.get('episode_id', '?')}")
    print(f"{out}: frame {k} of {len(frames)}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
