#!/usr/bin/env python3
"""README examples as tests: runs every `sh` block of README.md and compares what each
command prints with the `#` lines the README shows beneath it.

    scripts/readme-check.py [--keep] [--update-pictures] [--no-setup]

The rules (the README's "Two commands" section states them for its writers):

* Every block fenced as ```sh runs, in README order, in one scratch copy of the repository
  (its tracked and untracked-but-not-ignored files), under bash with pipefail, stdin from
  /dev/null and the release binaries first on the PATH. Each command must exit 0 (show an
  error as `command || true`). A block right after the line `<!-- readme-check: skip -->`
  is not run.
* The `#` lines directly beneath a command (no blank line between) are its output: they are
  compared with what the command printed, stdout and stderr together, line by line from the
  first. Indentation counts, runs of blanks after it count as one; a number shown is written
  as printed (`135` is not `135.0`), or is the printed one rounded to fewer decimals in the
  same form (`0.2861` for 0.28607; a 0 shown must be printed 0). A line ending in `...` is
  compared by its beginning (how warnings are shown), a number right before the `...` being
  the printed one rounded (`0.28608...` for 0.2860784); a line `...` (or `... comment`)
  stands for any number of lines; more printed lines than shown is a mismatch unless the last
  shown line is `...`. A `#` line after a blank line, or before a command, is a comment.
* `<!-- readme-check: picture doc/NAME.png from FILE -->` before an image: doc/NAME.png must
  have the pixel size of FILE as the blocks wrote it (FILE looked up in the scratch copy, then
  in the repository, where scripts/demo.sh writes out/). `--update-pictures` copies FILE
  over doc/NAME.png instead of failing.

Exit status 0 when everything agrees, 1 with one report per disagreement (README line,
command, expected and printed line), 2 on bad usage. Python 3 standard library only.
"""

import argparse
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

BLOCK_TIMEOUT_S = 900
SKIP = "<!-- readme-check: skip -->"
PICTURE = re.compile(r"^\s*<!--\s*readme-check:\s*picture\s+(\S+)\s+from\s+(\S+)\s*-->\s*$")
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
CONTINUED = ("\\", "|", "&&", "||")


class Command:
    """A complete shell command of a block, the README line it starts on, and the output
    lines the README shows beneath it (README line, text)."""

    def __init__(self, line, text):
        self.line = line
        self.text = text
        self.expected = []

    def first_line(self):
        first = self.text.splitlines()[0].strip()
        return first if len(first) <= 100 else first[:97] + "..."


class Block:
    def __init__(self, line, skip):
        self.line = line
        self.skip = skip
        self.commands = []


def complete(text):
    """Whether `text` is a whole shell command (bash's syntax check, no trailing operator)."""
    if text.rstrip().endswith(CONTINUED):
        return False
    r = subprocess.run(["bash", "-n"], input=text, text=True, capture_output=True)
    return r.returncode == 0 and "here-document" not in r.stderr


def parse_readme(path):
    """The sh blocks of the README with their commands, and the picture markers."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    blocks, pictures = [], []
    i = 0
    while i < len(lines):
        m = PICTURE.match(lines[i])
        if m:
            pictures.append((i + 1, m.group(1), m.group(2)))
        if lines[i].strip() != "```sh":
            i += 1
            continue
        before = [x.strip() for x in lines[:i] if x.strip()]
        block = Block(i + 1, bool(before) and before[-1] == SKIP)
        i += 1
        pending, start = [], 0
        last = None  # the command whose output lines may follow
        while i < len(lines) and lines[i].strip() != "```":
            line, number = lines[i], i + 1
            i += 1
            if pending:
                pending.append(line)
                if complete("\n".join(pending)):
                    last = Command(start, "\n".join(pending))
                    block.commands.append(last)
                    pending = []
                continue
            stripped = line.strip()
            if not stripped:
                last = None
            elif stripped.startswith("#"):
                if last is not None:
                    text = stripped[1:]
                    last.expected.append((number, text[1:] if text.startswith(" ") else text))
            else:
                pending, start = [line], number
                last = None
                if complete(line):
                    last = Command(start, line)
                    block.commands.append(last)
                    pending = []
        if pending:
            sys.exit(f"readme-check: {path}:{start}: the command never ends (block at line {block.line})")
        i += 1
        blocks.append(block)
    return blocks, pictures


class Number:
    """A number of a line: its value and how it was written."""

    def __init__(self, text):
        self.text = text
        self.value = float(text)

    def half_unit(self):
        """Half a unit of the last digit written: 0.28608 -> 5e-6."""
        mantissa, _, exponent = self.text.lower().partition("e")
        decimals = len(mantissa.partition(".")[2])
        return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def tokens(line):
    """The line as a list of Numbers and text pieces: its indentation kept, the runs of
    blanks after it collapsed to one."""
    line = line.expandtabs().rstrip()
    body = line.lstrip()
    line = line[: len(line) - len(body)] + " ".join(body.split())
    out, pos = [], 0
    for m in NUMBER.finditer(line):
        if m.start() > pos:
            out.append(line[pos : m.start()])
        out.append(Number(m.group()))
        pos = m.end()
    if pos < len(line):
        out.append(line[pos:])
    return out


def decimals(n):
    return len(n.text.lower().partition("e")[0].partition(".")[2])


def same_number(shown, printed):
    """A number shown as printed, or the printed one rounded to fewer decimals in the same
    form (a decimal point and an exponent where the printed one has them)."""
    if shown.text == printed.text:
        return True
    form = lambda n: ("." in n.text, "e" in n.text.lower())
    return (
        form(shown) == form(printed)
        and decimals(shown) < decimals(printed)
        and abs(shown.value - printed.value) <= shown.half_unit() * (1 + 1e-9)
    )


def line_matches(expected, printed):
    """Whether a printed line is the one shown. Shown ending in `...`: the printed line
    begins so, its last word may go on and its last number rounds to the one shown."""
    prefix = expected.rstrip().endswith("...") and expected.strip() != "..."
    e = tokens(expected.rstrip()[:-3] if prefix else expected)
    p = tokens(printed)
    if prefix:
        p = p[: len(e)]
    if len(e) != len(p):
        return False
    for k, (x, y) in enumerate(zip(e, p)):
        last = prefix and k == len(e) - 1
        if isinstance(x, Number) and isinstance(y, Number):
            if last:
                if abs(x.value - y.value) > x.half_unit() * (1 + 1e-9):
                    return False
            elif not same_number(x, y):
                return False
        elif isinstance(x, str) and isinstance(y, str):
            if x != y and not (last and y.startswith(x.rstrip())):
                return False
        else:
            return False
    return True


def is_elision(text):
    t = text.strip()
    return t == "..." or t.startswith("... ")


def compare(expected, printed):
    """None when the printed lines fit the shown ones, else (README line or None, what was
    expected, the printed line number or None, what was printed)."""
    # segments of literal lines between elisions; the first is anchored at the start, the
    # last at the end unless an elision follows it
    segments, current = [], []
    for number, text in expected:
        if is_elision(text):
            segments.append(current)
            current = []
        else:
            current.append((number, text))
    segments.append(current)
    pos = 0
    for k, seg in enumerate(segments):
        anchored_start = k == 0
        anchored_end = k == len(segments) - 1
        if anchored_start:
            starts = [0]
        elif anchored_end:
            starts = [max(pos, len(printed) - len(seg))]
        else:
            starts = range(pos, len(printed) - len(seg) + 1)
        found = None
        for s in starts:
            if s + len(seg) <= len(printed) and all(
                line_matches(text, printed[s + j]) for j, (_, text) in enumerate(seg)
            ):
                found = s
                break
        if found is None:
            if not seg:
                found = pos
            elif anchored_start or anchored_end:
                s = starts[0]
                for j, (number, text) in enumerate(seg):
                    if s + j >= len(printed):
                        return number, text, None, "nothing more" if printed else "nothing"
                    if not line_matches(text, printed[s + j]):
                        return number, text, s + j + 1, printed[s + j]
            else:
                number, text = seg[0]
                return number, text, None, f"(no such line after printed line {pos})"
        pos = found + len(seg)
        if anchored_end and pos < len(printed):
            return None, "(no more lines)", pos + 1, printed[pos]
    return None


def scratch_copy(repo, dest):
    """Copies the repository's files (as a fresh clone would have them) into dest."""
    try:
        listed = subprocess.run(
            ["git", "-C", repo, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            capture_output=True, check=True,
        ).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError):
        shutil.copytree(repo, dest, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns(".git", "target", "out"))
        return
    for name in filter(None, listed):
        src = os.path.join(repo, name)
        if not os.path.isfile(src):
            continue  # deleted in the work tree
        os.makedirs(os.path.dirname(os.path.join(dest, name)), exist_ok=True)
        shutil.copy2(src, os.path.join(dest, name))


def run_block(block, scratch, logs, env):
    """Runs the block's commands in one bash; returns per command (status or None if it did
    not run, printed lines)."""
    script = ["set -o pipefail"]
    for k, c in enumerate(block.commands):
        out = os.path.join(logs, f"{block.line}-{k}.out")
        script.append(f"{{\n{c.text}\n}} > '{out}' 2>&1 < /dev/null")
        script.append(f"s=$?; echo $s > '{out}.status'; [ $s -eq 0 ] || exit 0")
    bash = subprocess.Popen(["bash", "-c", "\n".join(script)], cwd=scratch, env=env,
                            stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        bash.wait(timeout=BLOCK_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        # the command that was running gets no status: it is reported as not finished
        os.killpg(bash.pid, signal.SIGKILL)
        bash.wait()
    results = []
    for k in range(len(block.commands)):
        out = os.path.join(logs, f"{block.line}-{k}.out")
        if not os.path.exists(out + ".status"):
            results.append((None, []))
            continue
        with open(out + ".status") as f:
            status = int(f.read())
        with open(out, encoding="utf-8", errors="replace") as f:
            printed = [x.rstrip() for x in f.read().splitlines()]
        results.append((status, printed))
    return results


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return struct.unpack(">II", head[16:24])


def excerpt(printed, limit=12):
    shown = printed[:limit]
    more = f"\n      ... {len(printed) - limit} more lines" if len(printed) > limit else ""
    return "\n".join("      | " + x for x in shown) + more if shown else "      (nothing)"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--keep", action="store_true", help="keep the scratch copy and print its path")
    ap.add_argument("--update-pictures", action="store_true",
                    help="copy each picture's source over its doc/ file instead of failing")
    ap.add_argument("--no-setup", action="store_true",
                    help="do not run scripts/setup.sh first (the binaries must be built)")
    ap.add_argument("--readme", default="README.md", help="the README (default README.md)")
    args = ap.parse_args()

    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    readme = os.path.join(repo, args.readme)
    blocks, pictures = parse_readme(readme)
    if not args.no_setup:
        subprocess.run([os.path.join(repo, "scripts", "setup.sh")], check=True)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(repo, "target"))
    bindir = os.path.join(os.path.abspath(target), "release")
    for b in ("tarantula", "tarantula-track"):
        if not os.access(os.path.join(bindir, b), os.X_OK):
            sys.exit(f"readme-check: {bindir}/{b} is missing: run scripts/setup.sh")

    work = tempfile.mkdtemp(prefix="readme-check.")
    scratch, logs = os.path.join(work, "repo"), os.path.join(work, "logs")
    os.makedirs(logs)
    scratch_copy(repo, scratch)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
    env.pop("CARGO_TARGET_DIR", None)

    name = os.path.relpath(readme, repo)
    failures, commands, compared = [], 0, 0
    for block in blocks:
        if block.skip:
            print(f"{name}:{block.line}: skipped (marked)")
            continue
        t0 = time.monotonic()
        results = run_block(block, scratch, logs, env)
        bad = len(failures)
        for c, (status, printed) in zip(block.commands, results):
            if status is None:
                if os.path.exists(os.path.join(logs, f"{block.line}-{block.commands.index(c)}.out")):
                    failures.append(f"{name}:{c.line}: `{c.first_line()}`\n    did not finish"
                                    f" within {BLOCK_TIMEOUT_S} s (the block's limit)")
                break
            commands += 1
            head = f"{name}:{c.line}: `{c.first_line()}`"
            if status != 0:
                failures.append(f"{head}\n    exited with status {status}; it printed:\n{excerpt(printed)}")
                continue
            if not c.expected:
                continue
            compared += 1
            diff = compare(c.expected, printed)
            if diff:
                number, want, at, got = diff
                where = f"README line {number}" if number else "after the last shown line"
                got = f"printed line {at}: `{got}`" if at else f"printed {got}"
                hint = ""
                if number and not printed:
                    hint = ("\n    (a comment on the next command? put a blank line above it:"
                            " `#` lines right under a command are its output)")
                failures.append(
                    f"{head}\n    {where}: expected `{want}`\n    {got}{hint}\n"
                    f"    all it printed:\n{excerpt(printed, 40)}")
        verdict = "ok" if len(failures) == bad else f"{len(failures) - bad} failed"
        n = len(block.commands)
        print(f"{name}:{block.line}: {verdict} ({n} command{'s' if n != 1 else ''}, "
              f"{sum(1 for c in block.commands if c.expected)} with output shown, "
              f"{time.monotonic() - t0:.1f} s)", flush=True)

    for line, doc, source in pictures:
        src = next((p for p in (os.path.join(scratch, source), os.path.join(repo, source))
                    if os.path.isfile(p)), None)
        target_doc = os.path.join(repo, doc)
        if src is None:
            failures.append(f"{name}:{line}: picture {doc}: its source {source} was written by no block"
                            " and is not in the repository (scripts/demo.sh writes out/)")
            continue
        want, have = png_size(src), (png_size(target_doc) if os.path.isfile(target_doc) else None)
        if want is None:
            failures.append(f"{name}:{line}: {source} is not a PNG")
        elif have != want:
            if args.update_pictures:
                shutil.copyfile(src, target_doc)
                print(f"{name}:{line}: {doc} updated from {source} ({want[0]} x {want[1]})")
            else:
                got = f"{have[0]} x {have[1]}" if have else "missing"
                failures.append(f"{name}:{line}: {doc} is {got}, {source} is {want[0]} x {want[1]}"
                                " (scripts/readme-check.py --update-pictures copies it)")

    if args.keep:
        print(f"readme-check: scratch copy kept in {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print(f"\nFAIL {f}", file=sys.stderr)
    summary = (f"readme-check: {sum(not b.skip for b in blocks)} blocks run, {commands} commands, "
               f"{compared} outputs compared, {len(pictures)} pictures")
    if failures:
        print(f"\n{summary}: {len(failures)} disagreement{'s' if len(failures) > 1 else ''}",
              file=sys.stderr)
        return 1
    print(f"{summary}: all agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
