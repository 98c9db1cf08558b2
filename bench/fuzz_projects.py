"""Hostile project folders: seeded mutations of a real project, read by ``export`` and ``convert``.

    python bench/fuzz_projects.py [--cases N] [--seed S] [--timeout T] [--only FAMILY] [--against CHECKOUT]

The base project is the procedural horse of tests/markup_projects.py (4 grabbed frames, the
horse template placed on every frame). Each case copies it, applies one to three mutations
drawn by ``random.Random(f"{seed}:{case}")`` to project.json, markup.npz (its arrays and its
.npy headers), history.npz, project.lock, cache/ or frames/, and runs ``export --format
dlc-csv`` and ``convert`` on it in a forked child killed at ``--timeout``. Every case must end
in exit 0 or in a located error (``path: error: ...`` or ``path:line:col: error: ...``) and
leave every file of the folder, and the files its links point to, as they were. Counted:

- internal: ``internal error`` on standard error, a traceback, or a child that died
- hang: the child outlived the timeout
- changed: a file of the project (or a link's target outside it) changed
- accepted: a mutation the format refuses (a path out of the folder, a frame past the
  source, a confidence of 2, ...) and a command exited 0 anyway
- unlocated: a refusal whose message does not start with a file of the case
- 0:0: a refusal about a whole file that gives a fake position ``:0:0:``

``--against CHECKOUT`` runs the same cases, on the same base project, with the
``tui_mocap`` of another checkout (e.g. a worktree of main) first, and prints both side by
side. Exit 1 when this checkout has any internal error, hang, change or acceptance.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from project_mutations import FAMILIES, Case, make_case  # noqa: E402
COUNTS = ("cases", "accepted-ok", "refused", "internal", "hang", "changed", "accepted", "unlocated", "0:0")
FAILING = ("internal", "hang", "changed", "accepted")


@dataclass
class Outcome:
    number: int
    family: str
    mutations: list[str]
    seconds: float
    flags: list[str]  # of COUNTS
    detail: str = ""


# ---------------------------------------------------------------- the base project

def build_base(folder: Path) -> Path:
    """The horse project with the horse template placed on every frame."""
    sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
    from markup_projects import horse_project
    from test_project_document import place_everywhere

    from tui_mocap.markup_editor.session import MarkupSession

    project, _ = horse_project(folder, count=4)
    session = MarkupSession.open(project)
    session.apply_template("horse")
    place_everywhere(session)
    session.project.close()
    (project / "project.lock").write_text(json.dumps({"pid": 1, "host": "elsewhere", "command": "tui-mocap markup",
                                                     "since": "2026-12-15T20:00:00Z"}) + "\n")
    (project / "project.lock").unlink()  # a held lock refuses every case; mutations add their own
    (project / "cache").mkdir()
    return project


def _built_in(folder: Path) -> Path:
    """The base project built into ``folder`` itself (kept for later runs of the same cases)."""
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-build-") as scratch:
        built = build_base(Path(scratch))
        shutil.rmtree(folder)
        shutil.copytree(built, folder, symlinks=True)
    return folder


# ---------------------------------------------------------------- running a case

def fingerprint(*roots: Path) -> dict[str, str]:
    """Every entry under the roots: its kind, a link's target, a file's content hash."""
    seen = {}
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            for name in dirnames + filenames:
                path = Path(dirpath) / name
                st = path.lstat()
                if path.is_symlink():
                    seen[str(path)] = "link " + os.readlink(path)
                elif path.is_file():
                    seen[str(path)] = hashlib.sha1(path.read_bytes()).hexdigest()
                elif path.is_dir():
                    seen[str(path)] = "dir"
                else:
                    seen[str(path)] = f"special {st.st_mode:o}"
    return seen


_LOCATED = re.compile(r"^(?P<path>.+?)(?P<position>:\d+:\d+)?: error: ")


def run_commands(folder: Path, out: Path) -> tuple[list[int], str]:
    """In the child: export then convert; their exit codes and standard error."""
    from tui_mocap.cli import main

    codes = [main(["export", str(folder), "--format", "dlc-csv", "-o", str(out / "labels.csv")]),
             main(["convert", str(folder), "-o", str(out / "motion.bvh")])]
    return codes, ""


def run_case(case: Case, folder: Path, outside: Path, timeout: float) -> Outcome:
    out = folder.parent / "out"
    out.mkdir()
    before = fingerprint(folder, outside)
    errors = folder.parent / "stderr.txt"
    result = folder.parent / "result.json"
    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child: no return from here
        try:
            descriptor = os.open(errors, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(descriptor, 2)
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            sys.stderr = open(2, "w", closefd=False)
            sys.stdout = open(1, "w", closefd=False)
            codes, _ = run_commands(folder, out)
            result.write_text(json.dumps(codes))
            sys.stderr.flush()
            os._exit(0)
        except BaseException as error:  # noqa: BLE001 - escaped the command's own handler
            try:
                sys.stderr.write(f"internal error: escaped: {type(error).__name__}: {error}\n")
                sys.stderr.flush()
            finally:
                os._exit(3)
    flags: list[str] = []
    detail = ""
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.perf_counter() - start > timeout:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            flags.append("hang")
            detail = f"killed after {timeout:g} s"
            break
        time.sleep(0.005)
    seconds = time.perf_counter() - start
    text = errors.read_text(errors="replace") if errors.exists() else ""
    codes = json.loads(result.read_text()) if result.exists() else []
    if "hang" not in flags:
        if "internal error" in text or "Traceback" in text or len(codes) != 2 or any(c not in (0, 1) for c in codes):
            flags.append("internal")
            detail = next((line for line in text.splitlines() if "internal error" in line or "Error" in line), text[-300:])
        elif 1 in codes:
            flags.append("refused")
            lines = [line for line in text.splitlines() if ": error: " in line]
            first = lines[0] if lines else text.strip()[:300]
            match = _LOCATED.match(first)
            where = match and match.group("path")
            if not match or not (where.startswith(str(folder)) or where.startswith(str(out))):
                flags.append("unlocated")
            elif match.group("position") == ":0:0":
                flags.append("0:0")
            detail = first
        else:
            flags.append("accepted-ok")
        if case.must_refuse and 0 in codes:
            flags.append("accepted")
            detail = f"exit codes {codes}"
    if fingerprint(folder, outside) != before:
        flags.append("changed")
        after = fingerprint(folder, outside)
        detail += " changed: " + ", ".join(sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k)))[:300]
    return Outcome(case.number, case.family, case.mutations, seconds, flags, detail[:600])


def warm_up(base: Path) -> None:
    """Run both commands once on the unmutated base, so the forked children start with every
    module they import on use already loaded (a case then costs its own work only)."""
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-warm-") as scratch:
        folder = Path(scratch) / "horse.mocap"
        shutil.copytree(base, folder, symlinks=True)
        saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = io.StringIO()
        try:
            run_commands(folder, Path(scratch))
        finally:
            sys.stdout, sys.stderr = saved


def run_all(base: Path, cases: int, base_seed: int, timeout: float, only: str | None, dry: bool = False,
            record: Path | None = None, numbers: list[int] | None = None) -> list[Outcome]:
    """Every case in turn; with ``record``, each outcome is appended to it as one JSON line
    as it ends (a long run stopped early still compares its first cases)."""
    outcomes = []
    if not dry:
        warm_up(base)
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-projects-") as scratch_root:
        for number in numbers if numbers is not None else range(cases):
            scratch = Path(scratch_root) / str(number)
            scratch.mkdir()
            case, folder, outside = make_case(number, base_seed, base, scratch, only)
            if dry:  # the mutations only
                outcomes.append(Outcome(case.number, case.family, case.mutations, 0.0, ["accepted-ok"]))
            else:
                outcomes.append(run_case(case, folder, outside, timeout))
            if record is not None:
                with record.open("a") as stream:
                    stream.write(json.dumps(asdict(outcomes[-1])) + "\n")
            shutil.rmtree(scratch, ignore_errors=True)
    return outcomes


# ---------------------------------------------------------------- reporting

def table(outcomes: list[Outcome]) -> dict[str, Counter]:
    rows: dict[str, Counter] = {}
    for outcome in outcomes:
        for key in (outcome.family, "all"):
            row = rows.setdefault(key, Counter())
            row["cases"] += 1
            row.update(outcome.flags)
    return rows


def print_table(label: str, rows: dict[str, Counter]) -> None:
    print(label)
    print(f"  {'family':<14}" + "".join(f"{name:>12}" for name in COUNTS))
    for family in sorted(rows, key=lambda f: (f == "all", f)):
        print(f"  {family:<14}" + "".join(f"{rows[family][name]:>12}" for name in COUNTS))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=2000, help="cases (default 2000)")
    parser.add_argument("--seed", type=int, default=0, help="base seed of the mutations (default 0)")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds before a case counts as hung (default 10)")
    parser.add_argument("--only", choices=sorted(FAMILIES), help="only this family of mutations")
    parser.add_argument("--against", metavar="CHECKOUT", type=Path, help="also run the same cases with this checkout's code")
    parser.add_argument("--base", type=Path, help="the base project's folder (built there when missing; default: a temporary one)")
    parser.add_argument("--json", type=Path, help="append every outcome to this file as it ends, one JSON line each")
    parser.add_argument("--baseline", type=Path, help="outcomes recorded earlier (--json) of the same cases, shown side by "
                        "side; with fewer recorded cases, both tables count only the cases both runs have")
    parser.add_argument("--summarize", type=Path, metavar="FILE",
                        help="run nothing: print the outcomes recorded in FILE (--json), with --baseline beside them")
    parser.add_argument("--case", type=int, action="append", help="run only this case number (repeatable): a failure again")
    parser.add_argument("--dry", action="store_true", help="make the cases without running them (checks the mutations)")
    parser.add_argument("--show", type=int, default=40, help="failures listed (default 40)")
    args = parser.parse_args()

    if args.summarize is not None:
        return summarize([Outcome(**json.loads(line)) for line in args.summarize.read_text().splitlines() if line.strip()],
                         args, f"recorded in {args.summarize}")
    sys.path.insert(0, str(ROOT))
    os.environ["PYTHONPATH"] = str(ROOT)
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-base-") as base_root:
        base = args.base if args.base and (args.base / "project.json").exists() else None
        if base is None:
            (args.base or Path(base_root)).mkdir(parents=True, exist_ok=True)
            base = build_base(args.base or Path(base_root)) if args.base is None else _built_in(args.base)
        other = None
        if args.against is not None:
            with tempfile.NamedTemporaryFile(suffix=".json") as record:
                command = [sys.executable, str(args.against.resolve() / "bench" / "fuzz_projects.py"), "--cases",
                           str(args.cases), "--seed", str(args.seed), "--timeout", str(args.timeout), "--base", str(base),
                           "--json", record.name, "--show", "0"]
                if not (args.against / "bench" / "fuzz_projects.py").exists():
                    command[1] = str(Path(__file__).resolve())  # a checkout without this script: run ours on its code
                    command.append("--code=" + str(args.against.resolve()))
                if args.only:
                    command += ["--only", args.only]
                subprocess.run(command, check=False, env={**os.environ, "PYTHONPATH": str(args.against.resolve())},
                               stdout=subprocess.DEVNULL)
                other = [Outcome(**json.loads(line)) for line in Path(record.name).read_text().splitlines() if line.strip()]
        start = time.perf_counter()
        if args.json:
            args.json.write_text("")
        outcomes = run_all(base, args.cases, args.seed, args.timeout, args.only, args.dry, args.json, args.case)
        elapsed = time.perf_counter() - start
    print(f"{len(outcomes)} cases, base seed {args.seed}, timeout {args.timeout:g} s: {elapsed:.1f} s "
          f"(median case {sorted(o.seconds for o in outcomes)[len(outcomes) // 2]:.2f} s)")
    if other is not None:
        print_table(f"against {args.against}:", table(other))
    return summarize(outcomes, args, f"this checkout ({ROOT})")


def summarize(outcomes: list[Outcome], args: argparse.Namespace, label: str) -> int:
    """The tables (beside the recorded ``--baseline``, on the cases both have) and the failures."""
    if args.baseline is not None:
        recorded = [Outcome(**json.loads(line)) for line in args.baseline.read_text().splitlines() if line.strip()]
        common = {o.number for o in recorded} & {o.number for o in outcomes}
        print_table(f"recorded in {args.baseline} ({len(common)} cases in common):",
                    table([o for o in recorded if o.number in common]))
        outcomes = [o for o in outcomes if o.number in common]
    print_table(label + ":", table(outcomes))
    failures = [o for o in outcomes if set(o.flags) & set(FAILING + ("unlocated",))]
    for failure in failures[: args.show]:
        print(f"{'/'.join(f for f in failure.flags if f in FAILING + ('unlocated',))} (--seed {args.seed}, case "
              f"{failure.number}): {'; '.join(failure.mutations)}: {failure.detail}")
    return 1 if any(set(o.flags) & set(FAILING) for o in outcomes) else 0


if __name__ == "__main__":
    if any(arg.startswith("--code=") for arg in sys.argv):
        code = next(arg for arg in sys.argv if arg.startswith("--code="))
        sys.argv.remove(code)
        ROOT = Path(code.split("=", 1)[1])  # noqa: F811 - the checkout whose tui_mocap runs the cases
    raise SystemExit(main())
