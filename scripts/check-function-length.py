#!/usr/bin/env python3
"""Checks that no function in src/ is longer than 150 lines (from its first line to its closing
brace), as Universal Ctags finds them (Debian's universal-ctags; scripts/setup.sh installs it).

usage: scripts/check-function-length.py [--max N] [ROOT]

Prints one line per function over the limit, `FILE:LINE: NAME is N lines`, and exits 1 if there
is one; exits 0 silently otherwise. A long function is split into named parts: the limit is the
house rule that keeps each part readable on one screen or two.
"""
import argparse
import os
import shutil
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--max', type=int, default=150)
    ap.add_argument('root', nargs='?', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    a = ap.parse_args()
    ctags = shutil.which('ctags')
    if not ctags:
        print('check-function-length: ctags not found (scripts/setup.sh installs universal-ctags)', file=sys.stderr)
        return 2
    root = os.path.abspath(a.root)
    out = subprocess.run([ctags, '-R', '--languages=C++', '--kinds-C++=f', '--fields=+ne', '-x',
                          '--_xformat=%F\t%n\t%e\t%N', 'src'], cwd=root, capture_output=True, text=True)
    if out.returncode != 0:
        print('check-function-length: ctags failed: ' + out.stderr.strip(), file=sys.stderr)
        return 2
    problems = []
    for line in out.stdout.splitlines():
        parts = line.split('\t')
        if len(parts) != 4 or not parts[1].isdigit() or not parts[2].isdigit():
            continue  # a tag without an end line (a declaration)
        path, start, end, name = parts[0], int(parts[1]), int(parts[2]), parts[3]
        length = end - start + 1
        if length > a.max:
            problems.append((path, start, name, length))
    for path, start, name, length in sorted(problems):
        print(f'{path}:{start}: {name} is {length} lines (at most {a.max})')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
