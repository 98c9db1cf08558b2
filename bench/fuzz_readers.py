"""Many more fuzz cases than the test suite runs: seeded mutations through every reader.

    python bench/fuzz_readers.py [--cases N] [--seed S] [--corpus-bytes B] [--timeout T] [--only NAME] [--isolate]
                                 [--datasets N]

``--cases`` is per seed file (default 300); seeds are the generated files of
tests/fuzzing.py plus corpus files up to ``--corpus-bytes`` (default 400 kB). Prints, per
seed, how many cases were read, refused and failed, the slowest case, and every failure with
what to pass to reproduce it (``--seed S --only NAME`` and the case number). Exit 1 on any
failure. Throughput is reported against re-reading the unmutated seeds in the same run.

``--datasets N`` (default 300; 0 for none) then runs N hostile folders (tests/dataset_fuzzing.py:
mutated seeds among loops of links, fifos, sockets, dangling links, unreadable files and folders
named like motion files) through ``validate`` and ``convert`` of the folder, one in ten with
two processes, and counts internal errors, hangs and changed inputs.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from dataset_fuzzing import describe_dataset, run_dataset_cases  # noqa: E402
from fuzzing import Seed, corpus_seeds, describe, generated_seeds, read_seed, run_cases  # noqa: E402


def baseline_seconds(seeds: list[Seed]) -> float:
    """Seconds to read every seed once, unmutated: what a case costs before any mutation."""
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-base-") as scratch:
        total = 0.0
        for number, seed in enumerate(seeds):
            folder = Path(scratch) / str(number)
            folder.mkdir()
            for name, content in seed.beside.items():
                (folder / name).write_bytes(content)
            path = folder / seed.name
            path.write_bytes(seed.data)
            start = time.perf_counter()
            try:
                read_seed(seed, path)
            except Exception:  # noqa: BLE001 - a seed that does not read is a refusal too
                pass
            total += time.perf_counter() - start
    return total


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=300, help="cases per seed file (default 300)")
    parser.add_argument("--seed", type=int, default=0, help="base seed of the mutations (default 0)")
    parser.add_argument("--corpus-bytes", type=int, default=400_000, help="largest corpus file used (default 400 kB)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds before a case counts as hung (default 60)")
    parser.add_argument("--only", metavar="NAME", help="only the seed file of this name")
    parser.add_argument("--isolate", action="store_true",
                        help="run each case in a child process killed at the timeout (slower; survives cases that hang)")
    parser.add_argument("--datasets", type=int, default=300, metavar="N",
                        help="hostile folders run through validate and convert (default 300; 0 for none)")
    args = parser.parse_args()

    seeds = generated_seeds() + corpus_seeds(args.corpus_bytes)
    if args.only:
        seeds = [seed for seed in seeds if seed.name == args.only]
        if not seeds:
            parser.error(f"no seed file named {args.only!r}")
    outcomes = readers_hold(seeds, args) if args.cases > 0 else []
    failures = [o for o in outcomes if o.result == "failed"]
    for failure in failures:
        print(f"FAILED (--seed {args.seed} --only {failure.seed}, case {failure.case}): {describe(failure)[:600]}")
    return 1 if failures or not datasets_hold(seeds, args) else 0


def readers_hold(seeds: list[Seed], args: argparse.Namespace) -> list:
    """Run ``--cases`` mutations of every seed through its reader; print the table; the outcomes."""
    base = baseline_seconds(seeds)
    start = time.perf_counter()
    outcomes = run_cases(seeds, args.cases, args.seed, args.timeout, args.isolate)
    elapsed = time.perf_counter() - start

    print(f"{len(outcomes)} cases over {len(seeds)} seed files, base seed {args.seed}: {elapsed:.1f} s "
          f"({len(outcomes) / elapsed:.0f} cases/s; reading every seed once unmutated: {base * 1000:.1f} ms)")
    print(f"{'seed':<40} {'read':>6} {'refused':>8} {'failed':>7} {'slowest s':>10} {'median ms':>10}")
    for seed in seeds:
        mine = [o for o in outcomes if o.seed == seed.name]
        counts = Counter(o.result for o in mine)
        times = sorted(o.seconds for o in mine)
        print(f"{seed.name:<40} {counts['read']:>6} {counts['refused']:>8} {counts['failed']:>7} {times[-1]:>10.3f} "
              f"{times[len(times) // 2] * 1000:>10.2f}")
    slowest = max(outcomes, key=lambda o: o.seconds)
    print(f"slowest: {describe(slowest)[:300]}")
    return outcomes


def datasets_hold(seeds: list[Seed], args: argparse.Namespace) -> bool:
    """Run ``--datasets`` hostile folders; print the tally and every failure; whether none failed."""
    if args.datasets <= 0:
        return True
    motion_seeds = [seed for seed in seeds if seed.reader == "load" and not seed.name.endswith(".csv")]
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-datasets-") as scratch:
        start = time.perf_counter()
        outcomes = run_dataset_cases(motion_seeds, args.datasets, args.seed, Path(scratch), args.timeout)
        elapsed = time.perf_counter() - start
    failed = [o for o in outcomes if o.result == "failed"]
    tally = Counter("hang" if "still running" in o.detail else "changed input" if "changed" in o.detail
                    else "internal error" if "internal error" in o.detail else "other" for o in failed)
    entries = Counter(entry.split(" ")[0] if not entry.startswith(("folder", "link")) else " ".join(entry.split(" ")[:-1])
                      for o in outcomes for entry in o.entries)
    slowest = max(outcomes, key=lambda o: o.seconds)
    print(f"{len(outcomes)} hostile folders, base seed {args.seed}: {elapsed:.1f} s; "
          f"{sum(o.command[0] == 'convert' for o in outcomes)} convert, {sum(o.command[0] == 'validate' for o in outcomes)} validate, "
          f"{sum('2' in o.command for o in outcomes)} with --jobs 2")
    print("entries: " + ", ".join(f"{kind} {count}" for kind, count in sorted(entries.items())))
    print(f"failed {len(failed)} (internal errors {tally['internal error']}, hangs {tally['hang']}, "
          f"changed inputs {tally['changed input']}, other {tally['other']}); slowest {slowest.seconds:.2f} s")
    for failure in failed:
        print(f"FAILED (--seed {args.seed} --datasets {failure.case + 1}): {describe_dataset(failure)[:800]}")
    return not failed


if __name__ == "__main__":
    raise SystemExit(main())
