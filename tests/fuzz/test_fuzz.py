"""The fuzz target, bounded, in every test run: mutated corpus files and generated models (see fuzz_properties).

Hypothesis draws a seed and the seed draws the input: Hypothesis's own integers
lean to small values, which would leave most of the corpus bytes and most model
defects untried. The CI profile is derandomized, so the seeds are the same every run.
"""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from tests.fuzz import fuzz_documents
from tests.fuzz.fuzz_inputs import CHUNKS, corpus_files, generated, mutate, textured
from tests.fuzz.fuzz_properties import check_input

FILES = corpus_files()
seeds = st.integers(0, 2**32 - 1)


def mutated(seed: int) -> bytes:
    rng = random.Random(seed)
    edits = [(rng.randrange(4), rng.randrange(1 << 16), rng.randrange(1 << 16)) for _ in range(rng.randrange(1, 5))]
    return mutate(rng.choice(FILES), edits, rng.choice(FILES))


@settings(max_examples=60)
@given(seeds)
def test_mutated_corpus_files(seed):
    check_input(mutated(seed))


@settings(max_examples=60)
@given(seeds)
def test_generated_models(seed):
    rng = random.Random(seed)
    check_input(generated([rng.randrange(1 << 16) for _ in range(48)]))


def test_every_corpus_file_as_it_is():
    for data in FILES:
        check_input(data)


def test_every_damaged_packing_alone_and_beside_a_noop():
    for name in CHUNKS:
        check_input(textured({0: name}))
        check_input(textured({0: name, 1: "noop"}))


CONFIGS, BASELINES = fuzz_documents.seeds("configs"), fuzz_documents.seeds("baselines")


def test_every_seed_configuration_and_baseline_as_it_is():
    for data in CONFIGS:
        fuzz_documents.check_config(data)
    for data in BASELINES:
        fuzz_documents.check_baseline(data)


@settings(max_examples=60)
@given(seeds, st.integers(0, 2**16))
def test_mutated_configurations(seed, which):
    fuzz_documents.check_config(fuzz_documents.mutate(CONFIGS[which % len(CONFIGS)], seed))


@settings(max_examples=60)
@given(seeds, st.integers(0, 2**16))
def test_mutated_baselines(seed, which):
    fuzz_documents.check_baseline(fuzz_documents.mutate(BASELINES[which % len(BASELINES)], seed))
