"""Coverage-guided fuzzing of avalint with atheris, outside the test run.

Each input is one byte of mode and the rest: mode 0 takes the rest as a file
as it is, mode 1 mutates a corpus file with edits read from the rest (byte
flips, splices, truncations, edge values in i32 fields), mode 2 builds a
generated model from it, mode 3 reads the rest as a configuration file and mode 4 as a baseline
(``fuzz_documents``; seeds of both in ``tests/fuzz/seeds/``). Every input must pass ``fuzz_properties.check_input``:
no escaped exception, a safe fix keeps the content and leaves unsafe findings
unsafe, ``fix`` is idempotent with and without unsafe fixes, and ``check``
after ``fix`` offers nothing of the kind of fix that ran.

Run it from the repository root, after ``pip install -e '.[fuzz]'`` (atheris,
which has wheels for the CPython versions it supports). libFuzzer writes every
new input into the *first* directory it is given, so give it a scratch
directory first and the corpus after it, read-only::

    mkdir -p /tmp/ava-fuzz
    python -m tests.fuzz.fuzz_avalint -max_total_time=600 /tmp/ava-fuzz corpus/valid corpus/invalid
    AVALINT_NO_NATIVE=1 python -m tests.fuzz.fuzz_avalint -atheris_runs=100000 /tmp/ava-fuzz corpus/invalid

A failing input is written as ``crash-<sha1>`` in the working directory; name
that file instead of the directories to replay it. The bounded Hypothesis
version of the same target is ``tests/fuzz/test_fuzz.py``, part of every test
run.
"""

from __future__ import annotations

import sys

import atheris

with atheris.instrument_imports():
    from tests.fuzz.fuzz_documents import check_baseline, check_config
    from tests.fuzz.fuzz_inputs import corpus_files, generated, mutate
    from tests.fuzz.fuzz_properties import check_input

FILES = corpus_files()


def one_input(data: bytes) -> None:
    if not data:
        return
    provider = atheris.FuzzedDataProvider(data[1:])
    mode = data[0] % 5
    if mode == 0:
        check_input(data[1:])
    elif mode == 1:
        which, donor = provider.ConsumeIntInRange(0, len(FILES) - 1), provider.ConsumeIntInRange(0, len(FILES) - 1)
        edits = [
            (
                provider.ConsumeIntInRange(0, 3),
                provider.ConsumeIntInRange(0, 1 << 16),
                provider.ConsumeIntInRange(0, 1 << 16),
            )
            for _ in range(provider.ConsumeIntInRange(1, 4))
        ]
        check_input(mutate(FILES[which], edits, FILES[donor]))
    elif mode == 2:
        check_input(generated(provider.ConsumeIntListInRange(48, 0, 1 << 16)))
    elif mode == 3:
        check_config(data[1:])
    else:
        check_baseline(data[1:])


def main() -> None:
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
