"""Seeded mutations of generated and corpus files through every reader and loader.

Each case must end in a motion with finite values and a sane frame time, or in a
MotionFileError, within a generous time bound (a hang or a traceback fails the case).
bench/fuzz_readers.py runs the same cases by the thousand.
"""

from __future__ import annotations

import random

import pytest

from fuzzing import MUTATIONS, Outcome, Seed, corpus_seeds, describe, generated_seeds, mutate, run_case, run_cases

# Cases take milliseconds; the bound only catches hangs and quadratic blow-ups, so it is
# generous enough for a loaded machine.
CASE_SECONDS = 20.0
GENERATED = generated_seeds()


def assert_all_handled(outcomes: list[Outcome]) -> None:
    failures = [describe(o) for o in outcomes if o.result == "failed"]
    assert not failures, "\n".join(failures)
    assert max(o.seconds for o in outcomes) < CASE_SECONDS


@pytest.mark.parametrize("seed", GENERATED, ids=[s.name for s in GENERATED])
def test_mixed_mutations_of_generated_files(seed: Seed):
    outcomes = run_cases([seed], 16, base_seed=12, timeout=CASE_SECONDS)
    assert_all_handled(outcomes)
    assert any(o.result == "refused" for o in outcomes), "the mutations never broke the file: the fuzzer is not biting"


@pytest.mark.parametrize("mutation", MUTATIONS, ids=[m.__name__ for m in MUTATIONS])
def test_each_mutation_on_every_generated_format(mutation, tmp_path):
    outcomes = []
    for number, seed in enumerate(GENERATED):
        folder = tmp_path / str(number)
        folder.mkdir()
        outcomes.append(run_case(seed, 0, 5, folder, CASE_SECONDS, only=[mutation], rounds=1))
    assert_all_handled(outcomes)


def test_corpus_files_mutated():
    seeds = corpus_seeds()
    if not seeds:
        pytest.skip("../shared/corpus not found beside the repository: only generated files are fuzzed")
    assert_all_handled(run_cases(seeds, 8, base_seed=7, timeout=CASE_SECONDS))


def test_cases_are_reproducible():
    seed = GENERATED[0]
    first, again = (random.Random("0:horse.bvh:3") for _ in range(2))
    assert mutate(seed.data, first) == mutate(seed.data, again)
