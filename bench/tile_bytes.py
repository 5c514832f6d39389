#!/usr/bin/env python3
"""Bytes on the wire of patchwork serve's tiles (docs/performance.md): the median size of
level-0, level-4 and level-8 tiles near the origin, in each compression, as they are and as
they go to a client that accepts gzip once the server has gzipped them (it does so while idle,
after answering a tile the first time); with the tileset and a subtree gzipped. Starts its own
server; prints one JSON object.

usage: bench/tile_bytes.py [--build build] [--root-level 9]
"""
import argparse
import json
import statistics
import sys
import time
import urllib.request

from running_serve import RunningServe


def fetch(url, gzip=False):
    req = urllib.request.Request(url, headers={'Accept-Encoding': 'gzip'} if gzip else {})
    with urllib.request.urlopen(req, timeout=120) as r:
        return r.read(), r.headers


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--build', default='build')
    ap.add_argument('--root-level', type=int, default=9)
    args = ap.parse_args()
    k = args.root_level
    with RunningServe(args.build, ['--root-level', str(k)], 'tile_bytes') as server:
        base = server.base
        tileset_bytes, _ = fetch(base + 'tileset.json')
        tileset = json.loads(tileset_bytes)
        tileset_gz, _ = fetch(base + 'tileset.json', gzip=True)
        template = tileset['root']['content']['uri']
        content_id = template.split('/')[1]
        result = {'tileset_json_bytes': len(tileset_bytes), 'tileset_json_gzip_bytes': len(tileset_gz)}
        subtree_uri = tileset['root']['implicitTiling']['subtrees']['uri'].replace('{level}', '0').replace('{x}', '0').replace('{y}', '0')
        result['root_subtree_gzip_bytes'] = len(fetch(base + subtree_uri, gzip=True)[0])
        for level, half in ((0, 4), (4, 3), (8, 1)):
            depth = k - level
            n = 1 << (depth - 1)  # world tile x = implicit x - n, z = n - 1 - y
            tiles = [(n + x, n - 1 - z) for x in range(-half, half) for z in range(-half, half)]
            for compression in ('meshopt', 'none'):
                cid = content_id.rsplit('-', 1)[0] + '-' + compression + content_id.rsplit('-', 1)[1].lstrip('abcdefghijklmnopqrstuvwxyz')
                urls = [f'{base}tiles/{cid}/{depth}/{x}/{y}.glb' for x, y in tiles]
                sizes = [len(fetch(u)[0]) for u in urls]
                time.sleep(1.5)  # idle: the server gzips what it answered
                gzipped = [len(fetch(u, gzip=True)[0]) for u in urls]
                result[f'level{level}_{compression}_median_kib'] = round(statistics.median(sizes) / 1024, 1)
                result[f'level{level}_{compression}_gzip_median_kib'] = round(statistics.median(gzipped) / 1024, 1)
                result[f'level{level}_{compression}_tiles'] = len(sizes)
        print(json.dumps(result))


if __name__ == '__main__':
    main()
