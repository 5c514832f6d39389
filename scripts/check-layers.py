#!/usr/bin/env python3
"""Checks that the source tree, the CMake link graph and the include lines tell the same story.

usage: scripts/check-layers.py BUILD_DIR/layers.json

CMake writes layers.json at configure time: every library and executable of ours, its folder,
its sources, its public headers (include/patchwork/) and the targets of ours it links. A
translation unit may include, directly or through other headers of ours, only headers owned by
its own target or by a target it links (transitively): the internal headers of a library's
folder (src/<folder>/x.hpp, included as "<folder>/x.hpp") and the public headers the library
declares. So no lower layer can include a higher one, and an include line names its layer.

Also checked: each folder of src/ holds at most one library; every .cpp under src/ is built by a
target; every public header is declared by exactly one library; every quoted include resolves;
each heavy dependency is linked by the one library that owns it (CGAL by tile, OpenVDB by clouds,
SQLite by cache, Embree by pathtrace, GL by render, Boost's Asio and Beast by serve), and OpenVDB is out of
reach of the generator, the cache, the scene writers, 3D Tiles and the server.
Prints one line per problem and exits 1 if there is any; exits 0 silently otherwise.
"""
import json
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)

# The one library of ours that may link each heavy dependency directly.
OWNERS = {
    'CGAL::CGAL': 'patchwork_tile',
    'OpenVDB::openvdb': 'patchwork_clouds',
    'PkgConfig::SQLITE3': 'patchwork_cache',
    'embree': 'patchwork_pathtrace',
    'PkgConfig::EPOXY': 'patchwork_render',
    'Boost::headers': 'patchwork_serve',
    'PkgConfig::HTTPLIB': None,  # the tests' and the load generator's HTTP client, no library's
}
# Libraries that must not reach OpenVDB through anything they link (the tile GLB needs meshes,
# not clouds).
WITHOUT_OPENVDB = ['patchwork_core', 'patchwork_world', 'patchwork_tile', 'patchwork_lod', 'patchwork_cache',
                   'patchwork_scene', 'patchwork_tiles3d', 'patchwork_serve']


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    manifest_path = sys.argv[1]
    with open(manifest_path) as f:
        targets = json.load(f)
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
    src, include, tests = (os.path.join(root, d) for d in ('src', 'include', 'tests'))
    problems = []

    def rel(path):
        return os.path.relpath(path, root)

    # Who owns what.
    # A folder belongs to the targets built from the sources in it (src/app: the three tools).
    header_owner = {}
    dir_targets = {}
    target_dirs = {}
    for name, t in targets.items():
        dirs = {os.path.dirname(os.path.realpath(s)) for s in t['sources']
                if os.path.realpath(s).startswith(root + os.sep)}
        target_dirs[name] = dirs
        for d in dirs:
            dir_targets.setdefault(d, []).append(name)
        for h in t['public_headers']:
            h = os.path.realpath(h)
            if h in header_owner:
                problems.append(f'{rel(h)} is a public header of both {header_owner[h]} and {name}')
            header_owner[h] = name
    for d, names in sorted(dir_targets.items()):
        libraries = [n for n in names if targets[n]['type'] == 'STATIC_LIBRARY']
        if d.startswith(src + os.sep) and len(libraries) > 1:
            problems.append(f'{rel(d)} holds {len(libraries)} libraries ({", ".join(sorted(libraries))}): one folder, one library')
    for h in sorted(os.listdir(os.path.join(include, 'patchwork'))):
        path = os.path.realpath(os.path.join(include, 'patchwork', h))
        if path not in header_owner:
            problems.append(f'include/patchwork/{h} is declared by no library (PUBLIC_HEADERS in its folder\'s CMakeLists.txt)')

    # What each target may include: its own folder and headers, and those of what it links.
    closure = {}

    def reach(name):
        if name in closure:
            return closure[name]
        out = {name}
        for dep in targets[name]['links']:
            if dep in targets:
                out |= reach(dep)
        closure[name] = out
        return out

    def owner_dirs(names):
        return set().union(*(target_dirs[n] for n in names))

    # Heavy dependencies: linked by their owners only, and OpenVDB out of the server's reach.
    def reach_all(name, seen):
        for dep in targets.get(name, {}).get('links', []):
            if dep not in seen:
                seen.add(dep)
                reach_all(dep, seen)
        return seen
    for name, t in sorted(targets.items()):
        if t['type'] != 'STATIC_LIBRARY':
            continue
        for dep in t['links']:
            if dep in OWNERS and OWNERS[dep] != name:
                owner = f'only {OWNERS[dep]}' if OWNERS[dep] else 'no library of ours'
                problems.append(f'{name} links {dep}, which {owner} may link')
    for name in WITHOUT_OPENVDB:
        if name in targets and 'OpenVDB::openvdb' in reach_all(name, set()):
            problems.append(f'{name} reaches OpenVDB (through what it links): it must build and link without it')

    built = set()
    for name, t in sorted(targets.items()):
        allowed = reach(name)
        allowed_dirs = owner_dirs(allowed)
        seen = set()
        stack = []
        for s in t['sources']:
            s = os.path.realpath(s)
            if not s.startswith(root + os.sep):
                continue  # third-party sources compiled into a target
            built.add(s)
            stack.append(s)
        while stack:
            path = stack.pop()
            if path in seen:
                continue
            seen.add(path)
            try:
                with open(path, encoding='utf-8') as f:
                    text = f.read()
            except OSError as e:
                problems.append(f'{rel(path)}: cannot read ({e.strerror})')
                continue
            for m in INCLUDE.finditer(text):
                name_inc = m.group(1)
                candidates = [os.path.join(include, name_inc), os.path.join(src, name_inc), os.path.join(tests, name_inc)]
                here = os.path.dirname(path)
                if not (here.startswith(src + os.sep) or here.startswith(tests + os.sep) or here.startswith(include + os.sep)):
                    candidates.insert(0, os.path.join(here, name_inc))  # bench/, fuzz/, examples/
                found = next((os.path.realpath(c) for c in candidates if os.path.isfile(c)), None)
                if found is None:
                    problems.append(f'{rel(path)}: #include "{name_inc}" resolves to no file of ours '
                                    '(internal headers are included with their folder: "tile/border.hpp")')
                    continue
                if found.startswith(include + os.sep):
                    owner = header_owner.get(found)
                    if owner is not None and owner not in allowed:
                        problems.append(f'{rel(path)} (built into {name}) includes "{name_inc}" of {owner}, '
                                        f'which {name} does not link')
                else:
                    folder = os.path.dirname(found)
                    if folder not in allowed_dirs:
                        owners = ', '.join(sorted(dir_targets.get(folder, ['no target'])))
                        problems.append(f'{rel(path)} (built into {name}) includes "{name_inc}" of {owners}, '
                                        f'which {name} does not link')
                stack.append(found)

    for dirpath, _, files in os.walk(src):
        for f in files:
            path = os.path.realpath(os.path.join(dirpath, f))
            if f.endswith('.cpp') and path not in built:
                problems.append(f'{rel(path)} is built by no target')

    for p in problems:
        print('check-layers: ' + p)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
