"""Median response time of the viewer's /api/result endpoint at ~10k and ~50k axis nodes.

A real server on 127.0.0.1 (port 0) in a thread, queried with urllib as the page does on a
slider move: each request another threshold (so nothing is answered from a cache of views),
restoration on. The axis is built once per input before timing (the first request); the
issue's targets are a median <= 100 ms at 10k nodes and <= 300 ms at 50k.

Inputs: the built-in 'animal' shape rasterised at 2200 px (one copy: ~10k nodes; five side
by side: ~50k). Run: ``python benchmarks/viewer_latency.py [--repeat N]``.
"""

import argparse
import json
import statistics
import threading
import time
import urllib.request

import numpy as np
from skimage.draw import polygon

from medial_denoise.io import InputShape
from medial_denoise.synthetic import clean_shape
from medial_denoise.viewer import make_server

RESOLUTION = 2200


def animal_mask(copies):
    geom = clean_shape("animal", resolution=RESOLUTION)
    ring = geom.exterior if hasattr(geom, "exterior") else geom.geoms[0].exterior
    x, y = np.asarray(ring.coords).T
    tile = np.zeros((RESOLUTION, RESOLUTION), dtype=bool)
    rr, cc = polygon(y, x, tile.shape)
    tile[rr, cc] = True
    return np.hstack([tile] * copies)


def fetch(url):
    t0 = time.perf_counter()
    with urllib.request.urlopen(url, timeout=600) as resp:
        body = resp.read()
    return time.perf_counter() - t0, body


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="requests per mode (default 15)")
    args = parser.parse_args()
    shapes = [InputShape(f"animal-x{k}", animal_mask(k), "mask") for k in (1, 5)]
    srv = make_server(shapes)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{srv.server_address[1]}/api/result"
    try:
        print(f"{'input':<12}{'nodes':>8}{'mode':>9}{'median ms':>11}{'max ms':>9}{'KiB':>9}")
        for index, shape in enumerate(shapes):
            first, body = fetch(f"{base}?input={index}&compact=1")  # builds the axis
            n_nodes = json.loads(body)["n_nodes"]
            print(f"{shape.name:<12}{n_nodes:>8}{'build':>9}{first * 1e3:>11.0f}")
            for mode in ("compact", "full"):
                times, size = [], 0
                for i, pct in enumerate(np.geomspace(0.05, 5, args.repeat)):
                    flag = "&compact=1" if mode == "compact" else ""
                    # a slightly different tolerance each time: no two requests are equal
                    url = f"{base}?input={index}&threshold={pct:.4f}%25&tolerance={0.1 + i * 1e-4}"
                    seconds, body = fetch(url + flag)
                    times.append(seconds)
                    size = len(body)
                med, top = statistics.median(times) * 1e3, max(times) * 1e3
                print(f"{'':<12}{n_nodes:>8}{mode:>9}{med:>11.1f}{top:>9.1f}{size / 1024:>9.0f}")
    finally:
        srv.shutdown()
        srv.server_close()


if __name__ == "__main__":
    main()
