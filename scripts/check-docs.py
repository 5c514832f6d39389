#!/usr/bin/env python3
"""Checks the project's documents: README.md, docs/*.md and bench/README.md.

usage: scripts/check-docs.py

Reports one line per problem, `FILE:LINE: what`, and exits 1 when there is one:
  - README.md is longer than 300 lines;
  - a relative link or image does not resolve to a file or directory inside the repository, points
    outside it (../shared/...), is an absolute path, or names an anchor its target page lacks
    (GitHub's heading anchors); a document names ../shared at all;
  - a document reads like a diary: "first pass" .. "ninth pass", "slow phase", "fast phase",
    "issue 14" / "issue #14", or a date such as 2026-12-21 (case-insensitive, code blocks too);
  - README.md's "Quick start" lacks a ```sh block with `bash scripts/run.sh` and
    `bash scripts/test.sh`.
Links with a scheme (https:, mailto:) are not followed. Exits 0 and prints nothing when all is
well. Python 3 standard library only.
"""
import pathlib
import re
import sys
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parent.parent
README_MAX_LINES = 300
QUICK_START = ["bash scripts/run.sh", "bash scripts/test.sh"]

DIARY = [
    (re.compile(r"\b(first|second|third|fourth|fifth|sixth|seventh|eighth|ninth) pass\b", re.I), "a pass of work"),
    (re.compile(r"slow phase", re.I), "a machine's phase"),
    (re.compile(r"fast phase", re.I), "a machine's phase"),
    (re.compile(r"\bissue #?[0-9]+", re.I), "an issue number"),
    (re.compile(r"\b20[0-9]{2}-[0-9]{2}-[0-9]{2}\b"), "a date"),
]
# A path outside the checkout, linked or not (the project's notes live beside it, not in it).
OUTSIDE = re.compile(r"\.\./shared\b")

FENCE = re.compile(r"^\s{0,3}(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*(<[^>]*>|[^)\s]+)(?:\s+(?:\"[^\"]*\"|'[^']*'))?\s*\)")
REFERENCE_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)")
HTML_LINK = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*[\"']([^\"']+)[\"']", re.I)
HTML_ANCHOR = re.compile(r"<[a-z]+\b[^>]*?\b(?:id|name)\s*=\s*[\"']([^\"']+)[\"']", re.I)
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
SCHEME = re.compile(r"^[a-z][a-z0-9+.-]*:", re.I)


def documents():
    docs = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md")) + [ROOT / "bench" / "README.md"]
    return [d for d in docs if d.is_file()]


def rel(path):
    return path.relative_to(ROOT).as_posix()


def prose_lines(text):
    """(line number, line) outside fenced code blocks, code spans blanked out."""
    inside = None
    for n, line in enumerate(text.split("\n"), start=1):
        m = FENCE.match(line)
        if m:
            if inside is None:
                inside = m.group(1)
            elif m.group(1) == inside:
                inside = None
            continue
        if inside is None:
            yield n, CODE_SPAN.sub(lambda c: c.group(1) + "x" * len(c.group(2)) + c.group(1), line)


def slug(heading):
    """GitHub's anchor for a heading's text."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links and images: their text
    text = re.sub(r"<[^>]+>", "", text).replace("`", "").replace("*", "")
    text = text.strip().lower()
    text = "".join(c for c in text if c.isalnum() or c in " -_")
    return text.replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        found, seen = set(), {}
        text = path.read_text(encoding="utf-8")
        inside = None
        for line in text.split("\n"):
            m = FENCE.match(line)
            if m:
                inside = m.group(1) if inside is None else (None if m.group(1) == inside else inside)
                continue
            if inside is not None:
                continue
            h = HEADING.match(line)
            if h:
                base = slug(h.group(2))
                k = seen.get(base, 0)
                seen[base] = k + 1
                found.add(base if k == 0 else f"{base}-{k}")
            for a in HTML_ANCHOR.findall(line):
                found.add(a)
        cache[path] = found
    return cache[path]


def check_link(doc, n, target, problems):
    target = target.strip()
    if target.startswith("<") and target.endswith(">"):
        target = target[1:-1].strip()
    if not target or SCHEME.match(target):
        return
    where = f"{rel(doc)}:{n}"
    path_part, _, fragment = target.partition("#")
    path_part = urllib.parse.unquote(path_part.split("?", 1)[0])
    if path_part.startswith("/"):
        problems.append(f"{where}: link '{target}' is an absolute path; make it relative to {rel(doc)}")
        return
    resolved = (doc.parent / path_part).resolve() if path_part else doc
    try:
        resolved.relative_to(ROOT)
    except ValueError:
        problems.append(f"{where}: link '{target}' points outside the repository")
        return
    if not resolved.exists():
        problems.append(f"{where}: link '{target}' does not resolve: no {rel(resolved)}")
        return
    if fragment and resolved.is_file() and resolved.suffix == ".md":
        if urllib.parse.unquote(fragment).lower() not in anchors(resolved):
            problems.append(f"{where}: link '{target}': {rel(resolved)} has no heading with the anchor '#{fragment}'")


def check_links(doc, text, problems):
    for n, line in prose_lines(text):
        targets = [m.group(1) for m in INLINE_LINK.finditer(line)]
        targets += HTML_LINK.findall(line)
        m = REFERENCE_DEF.match(line)
        if m:
            targets.append(m.group(1))
        for t in targets:
            check_link(doc, n, t, problems)


def check_diary(doc, text, problems):
    for n, line in enumerate(text.split("\n"), start=1):
        for pattern, what in DIARY:
            for m in pattern.finditer(line):
                problems.append(f"{rel(doc)}:{n}: '{m.group(0)}' is {what}: documents describe the present, "
                                "the history belongs in the commit log")


def check_outside(doc, text, problems):
    for n, line in enumerate(text.split("\n"), start=1):
        if OUTSIDE.search(line):
            problems.append(f"{rel(doc)}:{n}: names '../shared', outside the repository: a document must stand on its own")


def check_quick_start(readme, text, problems):
    lines = text.split("\n")
    start = next((k for k, l in enumerate(lines) if HEADING.match(l) and "quick start" in l.lower()), None)
    if start is None:
        problems.append(f"README.md: no 'Quick start' section (it must show {' and '.join(QUICK_START)})")
        return
    level = len(HEADING.match(lines[start]).group(1))
    commands, inside, k = set(), None, start + 1
    while k < len(lines):
        line = lines[k]
        h = HEADING.match(line)
        if inside is None and h and len(h.group(1)) <= level:
            break
        m = FENCE.match(line)
        if m:
            if inside is None:
                inside = line.strip()[3:].strip().lower() or "-"
            else:
                inside = None
        elif inside == "sh":
            for c in QUICK_START:
                if re.match(re.escape(c) + r"(\s|$)", line.strip()):
                    commands.add(c)
        k += 1
    for c in QUICK_START:
        if c not in commands:
            problems.append(f"README.md:{start + 1}: the Quick start has no ```sh block with '{c}'")


def main(argv):
    if argv:
        print(__doc__.strip().split("\n\n")[1].split("\n")[0], file=sys.stderr)
        return 2
    problems = []
    readme = ROOT / "README.md"
    if not readme.is_file():
        problems.append("README.md: missing")
    for doc in documents():
        try:
            text = doc.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            problems.append(f"{rel(doc)}: cannot read: {e}")
            continue
        if doc == readme:
            count = len(text.splitlines())
            if count > README_MAX_LINES:
                problems.append(f"README.md: {count} lines, more than {README_MAX_LINES}: move the depth to docs/")
            check_quick_start(doc, text, problems)
        check_links(doc, text, problems)
        check_diary(doc, text, problems)
        check_outside(doc, text, problems)
    for p in problems:
        print(f"check-docs: {p}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
