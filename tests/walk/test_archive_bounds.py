"""What an archive may cost is bounded where its bytes enter: a zip whose entries overlap is refused
whole, and ``max-archive-bytes`` caps what one archive decompresses, listing and reading alike."""

from __future__ import annotations

from tests.cli.cli_helpers import ONLY, end_id_bytes
from tests.walk.walk_helpers import findings, overlapping_zip, tar_of, zip_of

JSONL = [*ONLY, "--output-format", "json-lines"]
CONFIG = 'select = ["AVA100", "AVA105"]\nmax-archive-bytes = {}\n'


def test_an_overlapping_entry_zip_bomb_is_refused_before_any_member_is_read(project, invoke, inflated):
    overlapping_zip(project / "bomb.zip", entries=20, kernel=4_000_000)
    result = invoke("check", *JSONL, "bomb.zip")
    assert result.exit_code == 1
    [(file, code, message)] = findings(result)
    assert (file, code) == ("bomb.zip", "AVA100")
    assert "entries 'm000.ava' and 'm001.ava' overlap" in message
    # Nothing decompressed (each of the 20 entries decompressed its 4 MB before).
    assert inflated[0] == 0


def test_an_entry_that_runs_into_the_central_directory_is_refused(project, invoke):
    path = zip_of(project / "a.zip", [("m.ava", end_id_bytes())])
    data = bytearray(path.read_bytes())
    central = data.rfind(b"PK\x01\x02")
    data[central + 20:central + 24] = (len(data)).to_bytes(4, "little")  # its compressed size: past the end
    path.write_bytes(bytes(data))
    [(file, code, message)] = findings(invoke("check", *JSONL, "a.zip"))
    assert (file, code) == ("a.zip", "AVA100") and "runs into the central directory" in message


def test_a_zip_is_read_no_further_than_max_archive_bytes(project, invoke, inflated):
    zip_of(project / "many.zip", [(f"m{index}.ava", b"\0" * 1_000_000) for index in range(6)])
    (project / "avalint.toml").write_text(CONFIG.format(2_500_000))
    result = invoke("check", "--output-format", "json-lines", "many.zip")
    assert result.exit_code == 1
    [(file, code, message)] = findings(result)
    assert (file, code) == ("many.zip", "AVA100")
    assert "more than 2500000 bytes (max-archive-bytes): m2.ava and the members after it not read" in message
    assert inflated[0] <= 2_000_000 + 64 * 1024  # m0 and m1, and not a byte of the others


def test_a_compressed_tar_is_never_decompressed_past_max_archive_bytes(project, invoke, inflated):
    """A 200 MB member (not even a .ava one) in a .tar.gz of 200 kB: the listing stops at the cap."""
    tar_of(project / "bomb.tar.gz", [("a.ava", end_id_bytes()), ("filler.bin", b"\0" * 200_000_000),
                                     ("b.ava", end_id_bytes())], "w:gz")
    (project / "avalint.toml").write_text(CONFIG.format(10_000_000))
    result = invoke("check", "--output-format", "json-lines", "bomb.tar.gz")
    assert result.exit_code == 1
    reported = findings(result)
    assert [(file, code) for file, code, _ in reported] == [("bomb.tar.gz!a.ava", "AVA105"),
                                                            ("bomb.tar.gz", "AVA100")]
    assert "more than 10000000 bytes decompressed (max-archive-bytes)" in reported[-1][2]
    assert inflated[0] < 10_000_000 + 2 * 1024 * 1024


def test_a_plain_tar_decompresses_nothing_and_is_not_bounded_by_max_archive_bytes(project, invoke):
    tar_of(project / "plain.tar", [(f"m{index}.ava", b"\0" * 1_000_000) for index in range(3)])
    (project / "avalint.toml").write_text(CONFIG.format(1_500_000))
    result = invoke("check", "--output-format", "json-lines", "plain.tar")
    assert result.exit_code == 0 and findings(result) == []


def test_a_header_claiming_a_huge_extended_name_sizes_no_allocation(project, invoke, inflated):
    """A GNU long-name header that claims 2**40 bytes is read in chunks, to the end of the stream or the cap."""
    import io
    import tarfile

    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz", format=tarfile.GNU_FORMAT) as archive:
        info = tarfile.TarInfo("x" * 200 + ".ava")  # a long name: a ././@LongLink header first
        data = end_id_bytes()
        info.size = len(data)
        archive.addfile(info, io.BytesIO(data))
    import gzip

    plain = bytearray(gzip.decompress(buffer.getvalue()))
    plain[124:136] = b"\x80" + (2**40).to_bytes(11, "big")  # base-256 size of the long-name header
    plain[148:156] = b"        "
    plain[148:155] = f"{sum(plain[:512]):06o}\0".encode()
    (project / "long.tar.gz").write_bytes(gzip.compress(bytes(plain)))
    result = invoke("check", *JSONL, "long.tar.gz")
    assert "internal error" not in result.stderr
    assert [(file, code) for file, code, _ in findings(result)] == [("long.tar.gz", "AVA100")]


def test_max_archive_bytes_must_be_a_whole_number(project, invoke):
    (project / "avalint.toml").write_text('max-archive-bytes = "lots"\n')
    result = invoke("check", "--output-format", "json-lines", ".")
    assert result.exit_code == 2 and "max-archive-bytes" in result.stderr
