#!/usr/bin/env python3
"""clang-tidy over RSOI's runtime and SDK (framework/, sdk/; not their tests), in parallel,
with a result cache keyed by the preprocessed translation unit, so an unchanged file costs one
preprocessor run. Exit 1 on any finding (the findings are printed as clang-tidy prints them).

Usage: scripts/tidy.py BUILD_DIR [FILE...]   (files: only those translation units)
RSOI_TIDY_DIRS="framework/ sdk/ libraries/ plugins/" widens the directories checked.
Cache: $RSOI_TIDY_CACHE, else $XDG_CACHE_HOME/rsoi/tidy, else ~/.cache/rsoi/tidy; RSOI_TIDY_CACHE=off
disables it.
"""
import concurrent.futures
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The runtime and the SDK. Libraries and plugins are formatted but not yet held to .clang-tidy:
# their ~85 translation units (Eigen, OpenCV, PCL) would add about 15 minutes to a cold CI run.
PRODUCT = tuple(os.environ.get("RSOI_TIDY_DIRS", "framework/ sdk/").split())
EXTRA = ["-Wno-unknown-warning-option"]


def product_file(rel: str) -> bool:
    if not rel.startswith(PRODUCT) or not rel.endswith(".cpp"):
        return False
    return "/test/" not in rel


def clang_command(command: str) -> list:
    """The compile command as clang sees it: GCC's precompiled header and its flags removed."""
    command = re.sub(r"-include \S*cmake_pch\.hxx", "", command)
    command = command.replace("-Winvalid-pch", "")
    return shlex.split(command)


def cache_dir() -> Path | None:
    env = os.environ.get("RSOI_TIDY_CACHE")
    if env == "off":
        return None
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "rsoi" / "tidy"


def key_of(entry: dict, config: bytes, version: bytes) -> str | None:
    """The hash of what clang-tidy would see: the preprocessed unit, the config, the tool version."""
    args = clang_command(entry["command"])
    out = []
    skip = False
    for a in args[1:]:
        if skip:
            skip = False
            continue
        if a == "-o":
            skip = True
            continue
        if a == "-c":
            continue
        out.append(a)
    cmd = ["clang++", "-E", "-P", *EXTRA, *out[:-1], out[-1], "-o", "-"] if out else None
    if cmd is None:
        return None
    p = subprocess.run(cmd, cwd=entry["directory"], capture_output=True)
    if p.returncode != 0:
        return None
    h = hashlib.sha256()
    for part in (p.stdout, config, version, entry["file"].encode()):
        h.update(part)
        h.update(b"\0")
    return h.hexdigest()


def run_one(entry: dict, db_dir: str, config: bytes, version: bytes, cache: Path | None):
    key = key_of(entry, config, version) if cache else None
    if key and (cache / key).exists():
        return entry["file"], 0, (cache / key).read_text(), True
    p = subprocess.run(["clang-tidy", "-p", db_dir, "--quiet", *[f"--extra-arg={e}" for e in EXTRA], entry["file"]],
                       cwd=ROOT, capture_output=True, text=True)
    text = p.stdout
    # clang-tidy exits 0 when it cannot read its configuration: a broken .clang-tidy must fail too.
    if "Error parsing" in p.stderr or "error:" in p.stderr.split("warnings generated")[0]:
        return entry["file"], 1, text + p.stderr, False
    if p.returncode == 0 and key:
        cache.mkdir(parents=True, exist_ok=True)
        (cache / key).write_text(text)
    return entry["file"], p.returncode, text, False


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    build = Path(sys.argv[1]).resolve()
    only = {str((Path.cwd() / f).resolve()) for f in sys.argv[2:]}
    db = json.loads((build / "compile_commands.json").read_text())
    entries = []
    for e in db:
        f = str(Path(e["file"]).resolve())
        rel = os.path.relpath(f, ROOT)
        if product_file(rel) and (not only or f in only):
            entries.append(dict(e, file=f, command=shlex.join(clang_command(e["command"]))))
    db_dir = build / "tidy"
    db_dir.mkdir(exist_ok=True)
    (db_dir / "compile_commands.json").write_text(json.dumps(entries))
    config = (ROOT / ".clang-tidy").read_bytes()
    version = subprocess.run(["clang-tidy", "--version"], capture_output=True).stdout
    cache = cache_dir()
    failed = cached = 0
    jobs = int(os.environ.get("RSOI_JOBS") or os.cpu_count() or 1)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, e, str(db_dir), config, version, cache) for e in entries]
        for fut in concurrent.futures.as_completed(futures):
            f, rc, text, hit = fut.result()
            cached += hit
            if rc != 0:
                failed += 1
                sys.stdout.write(text)
                sys.stdout.flush()
    print(f"clang-tidy: {len(entries)} translation units ({cached} unchanged since a clean run), "
          f"{failed} with findings", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
