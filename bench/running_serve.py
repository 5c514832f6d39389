"""A `patchwork serve` process for the bench scripts (tile_bytes.py, serve_connections.py,
soak_serve.py): started on a free port with its output in a temporary log, waited for until it
says where it listens (10 s at most), and stopped with SIGTERM.

    with RunningServe(build, ['--threads', '2']) as s:
        urllib.request.urlopen(s.base + 'tileset.json')   # s.port, s.pid too
"""
import os
import subprocess
import sys
import tempfile
import time


class RunningServe:
    def __init__(self, build, args, name='serve'):
        self.log = tempfile.NamedTemporaryFile('w+', suffix='.log')
        self.process = subprocess.Popen([os.path.join(build, 'patchwork'), 'serve', '--port', '0'] + list(args),
                                        stdout=self.log, stderr=subprocess.STDOUT)
        self.pid = self.process.pid
        self.base = None
        for _ in range(100):
            self.log.seek(0)
            first = self.log.readline()
            if first.startswith('listening on'):
                self.base = first.split()[-1]  # http://127.0.0.1:PORT/
                break
            if self.process.poll() is not None:
                break
            time.sleep(0.1)
        if not self.base:
            self.log.seek(0)
            self.stop()
            sys.exit(f'{name}: the server did not start:\n{self.log.read()}')
        self.port = int(self.base.rstrip('/').rsplit(':', 1)[1])

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.process.kill()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
