#!/usr/bin/python3
"""The key tables of configs/README.md, rendered from `agent print-config`, so that they cannot drift from the code.

Runs AGENT print-config (every key with its doc comment and default) and prints, per section, a markdown table of
every key: its name, its default and its doc comment as the agent prints them. It also runs print-config once
for each algorithm the `agent.algorithm` comment names and lists the keys whose default changes with it.

Usage:
  /usr/bin/python3 configs/readme_table.py [--agent build/bin/agent] [--write configs/README.md | --check configs/README.md]
Prints the tables. --write replaces the lines between `<!-- keys:begin -->` and `<!-- keys:end -->` in the file
with them; --check exits 1 when that block differs (what the test does with the committed file).
Exits 2 when print-config fails or prints a key without a doc comment, or the file lacks the markers.
"""
import argparse
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
AGENT = os.path.join(ROOT, "build", "bin", "agent")
README = os.path.join(ROOT, "configs", "README.md")
BEGIN = "<!-- keys:begin -->"
END = "<!-- keys:end -->"
REGENERATE = "/usr/bin/python3 configs/readme_table.py --write configs/README.md"


class ConfigTableError(ValueError):
    """print-config failed or printed something the tables cannot hold; the message says what."""


def print_config(agent, algorithm=None):
    """The text `agent print-config [--algorithm A]` prints (the machine's OpenBLAS kernels kept)."""
    cmd = [agent, "print-config"] + (["--algorithm", algorithm] if algorithm else [])
    env = dict(os.environ, LC_BLAS_CORE="keep")
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=60)
    except OSError as e:
        raise ConfigTableError(f"cannot run {agent}: {e.strerror} (build it: launch_scripts/build.sh)") from None
    if done.returncode != 0:
        raise ConfigTableError(f"{' '.join(cmd)} exited with {done.returncode}: {done.stderr.strip()}")
    return done.stdout


def parse(text):
    """[(section, key, default, doc)] in print-config's order. Comment lines before the first section are the
    file's header; every key needs its own comment lines right above it."""
    entries, section, doc = [], None, []
    for n, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            if section is not None:
                doc = []
            continue
        if stripped.startswith("#"):
            if section is not None:
                doc.append(stripped[1:].strip())
            continue
        m = re.fullmatch(r"\[([A-Za-z0-9_.]+)\]", stripped)
        if m:
            section, doc = m.group(1), []
            continue
        m = re.fullmatch(r"([A-Za-z0-9_]+)\s*=\s*(.+)", stripped)
        if not m or section is None:
            raise ConfigTableError(f"print-config line {n}: {line!r} is neither a section, a comment nor a key")
        if not doc:
            raise ConfigTableError(f"print-config line {n}: key {section}.{m.group(1)} has no doc comment")
        entries.append((section, m.group(1), m.group(2).strip(), " ".join(doc)))
        doc = []
    if not entries:
        raise ConfigTableError("print-config printed no key")
    return entries


def cell(text):
    """text safe inside a markdown table cell."""
    return text.replace("\\", "\\\\").replace("|", "\\|")


def algorithms(entries):
    """The algorithms the agent.algorithm comment names, in its order."""
    for section, key, _, doc in entries:
        if (section, key) == ("agent", "algorithm"):
            return list(dict.fromkeys(re.findall(r'"([a-z_]+)"', doc)))
    raise ConfigTableError("print-config printed no agent.algorithm")


def render(agent=AGENT):
    """The markdown of the block: the algorithm-dependent defaults, then one table per section."""
    entries = parse(print_config(agent))
    defaults = {(s, k): v for s, k, v, _ in entries}
    default_algorithm = defaults[("agent", "algorithm")].strip('"')
    changes = []
    for name in algorithms(entries):
        if name == default_algorithm:
            continue
        other = {(s, k): v for s, k, v, _ in parse(print_config(agent, name))}
        if set(other) != set(defaults):
            raise ConfigTableError(f"print-config --algorithm {name} prints other keys than print-config")
        moved = [f"`{s}.{k}` = `{other[(s, k)]}`" for s, k, _, _ in entries
                 if (s, k) != ("agent", "algorithm") and other[(s, k)] != defaults[(s, k)]]
        changes.append((name, moved))
    out = [f"Defaults as `agent print-config` prints them, for `agent.algorithm = \"{default_algorithm}\"`."]
    names = ", ".join(f"`{name}`" for name, _ in changes)
    if all(not moved for _, moved in changes):
        out[0] += f" With {names} instead (`--algorithm NAME` or the key) every other default is the same."
    else:
        out[0] += " With another algorithm (`--algorithm NAME` or the key):"
        out += [f"- `{name}`: " + (", ".join(moved) if moved else "every other default the same")
                for name, moved in changes]
    section = None
    for s, key, value, doc in entries:
        if s != section:
            section = s
            out += ["", f"### `[{s}]`", "", "| key | default | meaning |", "|---|---|---|"]
        out.append(f"| `{s}.{key}` | `{cell(value)}` | {cell(doc)} |")
    return "\n".join(out) + "\n"


def split_block(path):
    """(text up to the begin marker's line, the block, the rest from the end marker's line)."""
    try:
        with open(path) as f:
            lines = f.read().splitlines(keepends=True)
    except OSError as e:
        raise ConfigTableError(f"{path}: cannot read: {e.strerror}") from None
    begins = [i for i, line in enumerate(lines) if line.strip() == BEGIN]
    ends = [i for i, line in enumerate(lines) if line.strip() == END]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        raise ConfigTableError(f"{path}: needs one line {BEGIN} and, after it, one line {END}")
    b, e = begins[0], ends[0]
    return "".join(lines[:b + 1]), "".join(lines[b + 1:e]), "".join(lines[e:])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--agent", default=AGENT, help="the agent binary (default build/bin/agent)")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="FILE", help="replace the block between the markers in FILE")
    group.add_argument("--check", metavar="FILE", help="exit 1 when FILE's block differs from the tables")
    args = ap.parse_args(argv)
    try:
        text = render(args.agent)
        if args.write:
            before, _, after = split_block(args.write)
            tmp = args.write + ".tmp"
            with open(tmp, "w") as f:
                f.write(before + text + after)
            os.replace(tmp, args.write)
            return 0
        if args.check:
            if split_block(args.check)[1] != text:
                print(f"readme_table: the key tables of {args.check} differ from `agent print-config`; "
                      f"regenerate them with {REGENERATE}", file=sys.stderr)
                return 1
            return 0
    except ConfigTableError as e:
        print(f"readme_table: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
