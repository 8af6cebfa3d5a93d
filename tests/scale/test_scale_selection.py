"""Choosing the files: --files-from, --changed-since (real git repositories), --shard."""

from __future__ import annotations

import os
import subprocess

import pytest

from tests.cli.cli_helpers import ONLY, clean_bytes, end_id_bytes, write
from tests.scale.scale_helpers import files_of

JSONL = ["--output-format", "json-lines", "--select", "AVA100,AVA105,AVA001"]


def all_files(invoke, *args, input=None) -> list[str]:
    """Every file a run checked: AVA105 on each (every sample has a wrong end id)."""
    result = invoke("check", *ONLY, "--output-format", "json-lines", *args, input=input)
    assert result.exit_code in (0, 1), result.stderr
    return files_of(result.stdout)


def edited_bytes() -> bytes:
    """Another AVA105 file: a different wrong end id."""
    return end_id_bytes()[:-4] + b"YYYY"


def bad(project, *names):
    for name in names:
        write(project / name, end_id_bytes())


# -- --files-from ---------------------------------------------------------------


def test_files_from_a_file_checks_exactly_the_listed_files(project, invoke):
    bad(project, "a.ava", "b.ava", "sub/c.ava")
    (project / "list.txt").write_text("sub/c.ava\n\na.ava\n")
    assert all_files(invoke, "--files-from", "list.txt") == ["sub/c.ava", "a.ava"]


def test_files_from_stdin_nul_separated(project, invoke):
    bad(project, "a b.ava", "new\nline.ava", "c.ava")
    listed = b"new\nline.ava\0a b.ava\0"
    assert all_files(invoke, "--files-from", "-", "-0", input=listed) == ["new\nline.ava", "a b.ava"]


def test_files_from_adds_to_paths_given(project, invoke):
    bad(project, "a.ava", "d/b.ava")
    (project / "list.txt").write_text("a.ava\n")
    assert all_files(invoke, "--files-from", "list.txt", "d") == ["d/b.ava", "a.ava"]


def test_files_from_stdin_with_dash_path_is_a_usage_error(project, invoke):
    result = invoke("check", *ONLY, "--files-from", "-", "-", input=b"a.ava\n")
    assert result.exit_code == 2
    assert "--files-from -" in result.stderr


def test_listed_file_that_is_missing_is_ava100(project, invoke):
    (project / "list.txt").write_text("gone.ava\n")
    result = invoke("check", *ONLY, "--output-format", "json-lines", "--files-from", "list.txt")
    assert result.exit_code == 1
    assert '"AVA100"' in result.stdout and "gone.ava" in result.stdout


# -- --changed-since (real git) ---------------------------------------------------


def git(cwd, *args) -> str:
    return subprocess.run(
        ["git", "-c", "user.name=t", "-c", "user.email=t@example.org", "-c", "commit.gpgsign=false", *args],
        cwd=cwd, check=True, capture_output=True, text=True,
    ).stdout


@pytest.fixture
def repo(project):
    git(project, "init", "-q", "-b", "main")
    bad(project, "kept.ava", "edited.ava", "deleted.ava", "models/deep.ava")
    (project / "notes.txt").write_text("x")
    git(project, "add", "-A")
    git(project, "commit", "-q", "-m", "base")
    git(project, "tag", "base")
    return project


def test_changed_since_sees_commits_edits_untracked_and_skips_deleted(repo, invoke):
    git(repo, "checkout", "-q", "-b", "topic")
    write(repo / "committed.ava", end_id_bytes())
    git(repo, "add", "committed.ava")
    git(repo, "commit", "-q", "-m", "more")
    write(repo / "edited.ava", edited_bytes())  # changed in the working tree only
    write(repo / "untracked.ava", end_id_bytes())
    (repo / "deleted.ava").unlink()
    (repo / "notes.txt").write_text("changed, not a model")
    assert all_files(invoke, "--changed-since", "main") == ["committed.ava", "edited.ava", "untracked.ava"]


def test_changed_since_uses_the_merge_base(repo, invoke):
    git(repo, "checkout", "-q", "-b", "topic")
    write(repo / "mine.ava", end_id_bytes())
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", "topic")
    git(repo, "checkout", "-q", "main")
    write(repo / "theirs.ava", end_id_bytes())
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", "main moved")
    git(repo, "checkout", "-q", "topic")
    # main gained theirs.ava after the branch point: it is not a change of this branch.
    assert all_files(invoke, "--changed-since", "main") == ["mine.ava"]


def test_changed_since_within_the_paths_given_and_from_a_subdirectory(repo, invoke, monkeypatch):
    write(repo / "models/deep.ava", edited_bytes())
    write(repo / "top.ava", end_id_bytes())
    assert all_files(invoke, "--changed-since", "base", "models") == ["models/deep.ava"]
    monkeypatch.chdir(repo / "models")
    assert all_files(invoke, "--changed-since", "base") == ["deep.ava"]


def test_changed_since_nothing_changed_checks_nothing(repo, invoke):
    result = invoke("check", *ONLY, "--changed-since", "base")
    assert result.exit_code == 0
    assert "no .ava files" in result.stderr


def test_changed_since_with_files_from_keeps_listed_changed_files(repo, invoke):
    write(repo / "edited.ava", edited_bytes())
    (repo / "list.txt").write_text("kept.ava\nedited.ava\n")
    assert all_files(invoke, "--changed-since", "base", "--files-from", "list.txt") == ["edited.ava"]


@pytest.mark.parametrize(("in_repo", "args", "message"), [
    (False, ["--files-from", "nope.txt"], "--files-from nope.txt: cannot read it"),
    (False, ["--changed-since", "main"], "is not inside a git repository; run it in one"),
    (True, ["--changed-since", "no-such-branch"], "--changed-since no-such-branch: no such revision"),
])
def test_files_that_cannot_be_chosen_are_exit_2(project, invoke, in_repo, args, message):
    if in_repo:
        git(project, "init", "-q")
    result = invoke("check", *ONLY, *args)
    assert result.exit_code == 2
    assert message in result.stderr


def test_changed_since_in_a_shallow_clone_lacking_the_revision_advises_fetch_depth(repo, tmp_path, invoke,
                                                                                    monkeypatch):
    first = git(repo, "rev-parse", "HEAD").strip()
    write(repo / "second.ava", end_id_bytes())
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", "second")
    clone = tmp_path / "clone"
    git(tmp_path, "clone", "-q", "--depth", "1", f"file://{repo}", str(clone))
    monkeypatch.chdir(clone)
    result = invoke("check", *ONLY, "--changed-since", first)
    assert result.exit_code == 2
    assert "shallow clone" in result.stderr and "fetch-depth: 0" in result.stderr



def test_changed_sources_with_the_runs_scope_are_the_changed_files_a_walk_finds(repo, monkeypatch):
    """SPEC §5: with ``scope``, each changed file is left out as its closest configuration's ``exclude`` says,
    as a walk of the same tree leaves it out (``Run.exclusion`` gives those globs)."""
    import functools

    from avalint.cli.common import CommonOptions, resolve
    from avalint.workspace import selection

    write(repo / "avalint.toml", b'select = ["AVA105"]\n')
    write(repo / "game" / "avalint.toml", b'select = ["AVA105"]\nexclude = ["generated"]\n')
    for name in ("generated/x.ava", "game/generated/x.ava", "game/build/x.ava", "game/deep/generated.ava"):
        write(repo / name, end_id_bytes())
    # game/ replaces the default excludes (build) with its own; the top keeps the defaults
    kept = ["game/build/x.ava", "game/deep/generated.ava", "generated/x.ava"]
    expected = {(repo, "."): kept, (repo, "game"): kept[:2], (repo, "game/deep"): kept[1:2],
                (repo / "game", "."): kept[:2], (repo / "game", "deep"): kept[1:2]}
    for (where, top), files in expected.items():
        monkeypatch.chdir(where)
        run = resolve(CommonOptions())
        changed = selection.changed_files("base")
        walked = {os.path.realpath(source.path) for source in run.sources([top])}
        scope = functools.partial(run.exclusion, cache_dir=None)
        chosen = [os.path.realpath(source.path)
                  for source in selection.changed_sources([top], changed, run.excludes(), run.root, scope=scope)]
        assert chosen == sorted(walked & set(changed)), (where, top)
        assert [os.path.relpath(path, repo) for path in chosen] == files, (where, top)


def test_changed_since_leaves_out_what_each_files_closest_configuration_excludes(repo, invoke, monkeypatch):
    """SPEC §5: a nested configuration's ``exclude`` holds below it, as in a walk of the same tree."""
    write(repo / "avalint.toml", b'select = ["AVA105"]\n')
    write(repo / "game" / "avalint.toml", b'select = ["AVA105"]\nexclude = ["generated"]\n')
    for name in ("generated/x.ava", "game/generated/x.ava", "game/build/x.ava", "game/deep/generated.ava"):
        write(repo / name, end_id_bytes())

    def chosen(*args: str) -> list[str]:
        result = invoke("check", "--output-format", "json-lines", *args)
        assert result.exit_code == 1, result.stderr
        return sorted(files_of(result.stdout))

    # game/ replaces the default excludes (build) with its own; the top keeps the defaults
    assert chosen("--changed-since", "base") == ["game/build/x.ava", "game/deep/generated.ava", "generated/x.ava"]
    assert chosen("--changed-since", "base", "game") == ["game/build/x.ava", "game/deep/generated.ava"]
    assert chosen("game") == chosen("--changed-since", "base", "game")  # as a walk chooses them
    monkeypatch.chdir(repo / "game")
    assert chosen("--changed-since", "base") == ["build/x.ava", "deep/generated.ava"]
    isolated = chosen("--isolated", "--select", "AVA105", "--changed-since", "base")
    assert isolated == ["deep/generated.ava", "generated/x.ava"]

# -- --shard ----------------------------------------------------------------------


def many(project, count: int) -> list[str]:
    names = [f"d{index % 7}/m{index}.ava" for index in range(count)]
    bad(project, *names)
    return names


def test_shards_are_disjoint_and_cover_every_file(project, invoke):
    many(project, 60)
    everything = all_files(invoke, ".")
    shards = [all_files(invoke, "--shard", f"{k}/4", ".") for k in range(1, 5)]
    assert sorted(sum(shards, [])) == sorted(everything)
    assert len(everything) == 60
    assert all(shards), "every one of 4 shards gets some of 60 files"
    for shard in shards:  # each shard keeps the run's order
        assert shard == [name for name in everything if name in shard]


def test_adding_a_file_moves_only_that_file(project, invoke):
    many(project, 40)
    before = [set(all_files(invoke, "--shard", f"{k}/3")) for k in range(1, 4)]
    bad(project, "d1/newcomer.ava")
    after = [set(all_files(invoke, "--shard", f"{k}/3")) for k in range(1, 4)]
    assert [a - b for a, b in zip(after, before, strict=True)] == [
        {"d1/newcomer.ava"} if "d1/newcomer.ava" in a else set() for a in after
    ]
    assert all(b <= a for a, b in zip(after, before, strict=True))


def test_shard_is_by_path_from_the_project_root_whatever_the_working_directory(project, invoke, monkeypatch):
    many(project, 30)
    (project / "avalint.toml").write_text('select = ["AVA100", "AVA105"]\n')

    def shard(*args):
        result = invoke("check", "--output-format", "json-lines", "--shard", "2/3", *args)
        return files_of(result.stdout)

    from_root = shard("d3")
    monkeypatch.chdir(project / "d3")
    assert from_root and ["d3/" + name for name in shard()] == from_root


@pytest.mark.parametrize("value", ["0/4", "5/4", "x", "1/0", "2"])
def test_bad_shard_is_a_usage_error(project, invoke, value):
    result = invoke("check", *ONLY, "--shard", value)
    assert result.exit_code == 2
    assert "K/N" in result.stderr


def test_fix_fixes_only_its_shard(project, invoke):
    from avalint.workspace.selection import in_shard

    names = many(project, 20)  # every file has a wrong end id, which fix repairs
    for k in (1, 2):
        result = invoke("fix", "--isolated", "--select", "AVA105", "--shard", f"{k}/2")
        assert result.exit_code == 0, result.stderr
        fixed = {name for name in names if (project / name).read_bytes() == clean_bytes()}
        assert fixed == {name for name in names if any(in_shard(name, j, 2) for j in range(1, k + 1))}


def test_fix_takes_files_from(project, invoke):
    names = many(project, 3)
    (project / "list.txt").write_text(names[1] + "\n")
    result = invoke("fix", "--isolated", "--select", "AVA105", "--files-from", "list.txt")
    assert result.exit_code == 0, result.stderr
    assert [(project / name).read_bytes() == clean_bytes() for name in names] == [False, True, False]
