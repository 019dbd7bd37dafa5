"""How much of a collection of real CLUScripts cgalab reads and runs (issue 18).

Give it CLUCalc 4.3's example scripts (or GAALOP's test scripts): a folder of ``.clu`` files, or the git
directory of a repository that holds them (read with ``git show``, e.g. the one the ``fetch`` tool brings to
``/work/.mirror/foobarz+CLUCalcSource-4.3.3/repo``). Every script is parsed, then run under a small step and time
limit; it prints the share that parses and the share that runs, then the first error of each failing script,
grouped by its cause (the message without its line and numbers), most frequent first.

Run: ``.venv/bin/python benchmarks/clu_corpus.py PATH [PATH ...] [--dialect clucalc|gaalop|auto] [--list]``.
A path that does not exist is skipped with a note (the corpus is not part of this repository).
"""

from __future__ import annotations

import argparse
import collections
import pathlib
import re
import subprocess
import sys
import tempfile


def scripts(path: pathlib.Path, work: pathlib.Path) -> list[tuple[str, str, pathlib.Path]]:
    """(name, source, folder) of every ``.clu`` under ``path``: a folder, or a bare git directory (its HEAD's
    folders that hold scripts are written under ``work`` first, with their images)."""
    if (path / "HEAD").is_file() and (path / "objects").is_dir():  # a git directory
        names = subprocess.run(["git", f"--git-dir={path}", "ls-tree", "-r", "HEAD", "--name-only"], check=True,
                               capture_output=True, text=True).stdout.split("\n")
        folders = sorted({str(pathlib.PurePath(n).parent) for n in names if n.lower().endswith(".clu")})
        archive = subprocess.run(["git", f"--git-dir={path}", "archive", "HEAD", *folders], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(work)], input=archive, check=True)
        path = work
    return [(str(p.relative_to(path)), p.read_bytes().decode("latin-1"), p.parent)
            for p in sorted(path.rglob("*.clu"))]


def cause(message: str) -> str:
    """The kind of a failure: its message's first line, numbers replaced by #."""
    first = message.split("\n")[0]
    first = re.sub(r"^line \d+, column \d+: ", "", first)
    return re.sub(r"\b\d+(\.\d+)?\b", "#", first)


def main() -> int:
    """Print the shares that parse and run, and the failures by cause."""
    from cgalab import clu
    from cgalab.clu.limits import Budget

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("paths", nargs="+", type=pathlib.Path)
    ap.add_argument("--dialect", default="auto", help="clucalc, gaalop or auto (where the interpreter has them)")
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--list", action="store_true", help="also list every failing script with its error")
    args = ap.parse_args()
    corpus: list[tuple[str, str, pathlib.Path]] = []
    work = tempfile.TemporaryDirectory()
    for path in args.paths:
        if not path.exists():
            print(f"(skipped: {path} does not exist)")
            continue
        target = pathlib.Path(work.name) / str(len(corpus))
        target.mkdir()
        corpus += scripts(path, target)
    if not corpus:
        print("no scripts found")
        return 0
    parsed = ran = 0
    failures: dict[str, list[str]] = collections.defaultdict(list)
    listed = []
    options = {"dialect": args.dialect}
    for name, source, folder in corpus:
        try:
            clu.parse(source, Budget(args.seconds, args.steps), folder=str(folder), **options)
        except clu.ScriptError as error:
            failures["parse: " + cause(str(error))].append(name)
            listed.append((name, "parse", str(error).split("\n")[0]))
            continue
        except Exception as error:  # noqa: BLE001 - a crash is a finding too
            failures[f"parse crash: {type(error).__name__}: {error}"].append(name)
            continue
        parsed += 1
        try:
            clu.run(source, max_steps=args.steps, time_limit=args.seconds, folder=str(folder), **options)
            ran += 1
        except clu.ScriptError as error:
            failures["run: " + cause(str(error))].append(name)
            listed.append((name, "run", str(error).split("\n")[0]))
        except Exception as error:  # noqa: BLE001
            failures[f"run crash: {type(error).__name__}: {str(error)[:100]}"].append(name)
            listed.append((name, "crash", f"{type(error).__name__}: {error}"))
    n = len(corpus)
    print(f"{n} scripts: {100 * parsed / n:.0f} % parse ({parsed}), {100 * ran / n:.0f} % run ({ran})")
    for key, names in sorted(failures.items(), key=lambda item: -len(item[1])):
        shown = ", ".join(pathlib.PurePath(x).name for x in names[:4]) + (" ..." if len(names) > 4 else "")
        print(f"{len(names):4d}  {key}   [{shown}]")
    if args.list:
        for name, stage, message in listed:
            print(f"{stage:5s} {name}: {message}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
