#!/usr/bin/env python3
"""patchwork serve holding many connections (docs/performance.md): a normal client's tile
requests, answered from memory, timed with no other connection open and then with HELD
half-open connections (half a request line sent, then silence) and HELD idle keep-alive ones
(one request answered, then silence) held open; and the server's resident memory in both
states. Prints one JSON object.

usage: bench/serve_connections.py [--build build] [--held 5000] [--requests 4000]
"""
import argparse
import json
import resource
import socket
import sys
import time
import urllib.request

from running_serve import RunningServe


def rss_kib(pid):
    with open(f'/proc/{pid}/status') as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return 0


def read_response(sock, pending):
    """One response from a keep-alive socket (head and Content-Length of body)."""
    while b'\r\n\r\n' not in pending:
        chunk = sock.recv(65536)
        if not chunk:
            raise ConnectionError('the server closed the connection')
        pending += chunk
    head, _, rest = pending.partition(b'\r\n\r\n')
    status = int(head[9:12])
    length = 0
    for line in head.split(b'\r\n')[1:]:
        name, _, value = line.partition(b':')
        if name.strip().lower() == b'content-length':
            length = int(value)
    while len(rest) < length:
        chunk = sock.recv(65536)
        if not chunk:
            raise ConnectionError('the server closed the connection mid-answer')
        rest += chunk
    return status, rest[length:]


def timed_requests(port, paths, count):
    """`count` requests over one keep-alive connection, cycling through `paths`: latencies in ms
    and the number that failed."""
    sock = socket.create_connection(('127.0.0.1', port))
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    sock.settimeout(30)
    pending, latencies, failures = b'', [], 0
    for k in range(count):
        path = paths[k % len(paths)]
        start = time.perf_counter()
        sock.sendall(f'GET {path} HTTP/1.1\r\nHost: bench\r\n\r\n'.encode())
        try:
            status, pending = read_response(sock, pending)
        except (ConnectionError, socket.timeout):
            failures += count - k
            break
        latencies.append(1000 * (time.perf_counter() - start))
        failures += status != 200
    sock.close()
    latencies.sort()
    return latencies, failures


def percentile(values, q):
    return values[min(len(values) - 1, int(q * len(values)))] if values else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--build', default='build')
    ap.add_argument('--held', type=int, default=5000, help='half-open and idle connections, each')
    ap.add_argument('--requests', type=int, default=4000)
    args = ap.parse_args()
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    need = 2 * args.held + 64
    if hard < need:
        sys.exit(f'serve_connections: the open-files hard limit {hard} is below the {need} sockets this needs')
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))

    with RunningServe(args.build, ['--threads', '2', '--connections', str(need), '--head-timeout', '3600', '--idle-timeout', '3600'],
                      'serve_connections') as server:
        port = server.port
        # 64 level-0 tiles near the origin under root level 9, built once: then from memory.
        with urllib.request.urlopen(f'http://127.0.0.1:{port}/tileset.json', timeout=30) as r:
            tiles = json.load(r)['root']['content']['uri'].split('/{level}')[0]
        paths = [f'/{tiles}/9/{256 + x}/{255 - z}.glb' for x in range(-4, 4) for z in range(-4, 4)]
        timed_requests(port, paths, len(paths))
        timed_requests(port, paths, 500)  # warm both sides
        rss_alone = rss_kib(server.pid)
        alone, alone_failures = timed_requests(port, paths, args.requests)

        held = []
        start = time.perf_counter()
        for _ in range(args.held):
            s = socket.create_connection(('127.0.0.1', port))
            s.sendall(b'GET /tiles/9/256/255.glb HTTP/1.1\r\nHo')
            held.append(s)
        for _ in range(args.held):
            s = socket.create_connection(('127.0.0.1', port))
            s.settimeout(30)
            s.sendall(b'GET /healthz HTTP/1.1\r\nHost: bench\r\n\r\n')
            status, _ = read_response(s, b'')
            if status != 200:
                sys.exit(f'serve_connections: an idle connection\'s request got {status}')
            held.append(s)
        opened_s = time.perf_counter() - start
        time.sleep(1)
        rss_held = rss_kib(server.pid)
        loaded, loaded_failures = timed_requests(port, paths, args.requests)
        still_open = sum(1 for s in held if s.fileno() >= 0)
        for s in held:
            s.close()
        print(json.dumps({
            'held_half_open': args.held, 'held_idle': args.held, 'seconds_to_open': round(opened_s, 2),
            'requests': args.requests,
            'alone_p50_ms': round(percentile(alone, 0.5), 3), 'alone_p99_ms': round(percentile(alone, 0.99), 3),
            'held_p50_ms': round(percentile(loaded, 0.5), 3), 'held_p99_ms': round(percentile(loaded, 0.99), 3),
            'held_max_ms': round(loaded[-1] if loaded else 0.0, 3),
            'failures': alone_failures + loaded_failures,
            'rss_alone_mib': round(rss_alone / 1024, 1), 'rss_held_mib': round(rss_held / 1024, 1),
            'rss_ratio': round(rss_held / rss_alone, 2), 'connections_still_open': still_open,
        }))


if __name__ == '__main__':
    main()
