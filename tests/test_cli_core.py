import json


def test_read_builtin_json(run_cli):
    r = run_cli("read", "--profile", "thesis-parabola", "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["samples"] == 601 and info["depth_max_m"] == 30.0


def test_usage_error_exit_2(run_cli):
    r = run_cli("read", "--bogus")
    assert r.returncode == 2


def test_data_error_exit_1_one_line(run_cli):
    r = run_cli("read", "--profile", "nope")
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown built-in profile" in lines[0]
    assert "Traceback" not in r.stderr


def test_every_subcommand_has_help(run_cli):
    from ctdkit.cli import SUBCOMMANDS

    for name in SUBCOMMANDS:
        r = run_cli(name, "--help")
        assert r.returncode == 0 and "usage" in r.stdout


def test_help_table_matches_each_subcommand():
    # `ctdkit --help` comes from the table without importing the subcommands: it must say
    # what each subcommand's own parser says
    import argparse

    from ctdkit.cli import SUBCOMMANDS, build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    registered = {c.dest: c.help for c in sub._choices_actions}
    assert registered == {name: help_line for name, (_, help_line) in SUBCOMMANDS.items()}
    assert all(module == f"ctdkit.cli.{name}" for name, (module, _) in SUBCOMMANDS.items())


def test_top_level_help_and_version(run_cli):
    r = run_cli("--help")
    assert r.returncode == 0 and all(name in r.stdout for name in ("read", "fit", "reproduce"))
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("ctdkit ")
    r = run_cli("nope")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_closed_stdout_pipe_is_quiet(shared_data):
    # `ctdkit convert FILE - | head -c 1`: the reader goes away; no "Broken pipe" error
    # line, no traceback, exit 141 (128 + SIGPIPE) as Unix tools report it
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    env = {**os.environ, "PYTHONPATH": str(root)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "ctdkit", "convert", shared_data / "ctd" / "dPIRX010.cnv", "-"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        env=env,
    )
    assert os.read(proc.stdout.fileno(), 1)  # one byte: the rest (145 kB) cannot fit the pipe
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert proc.wait(timeout=120) == 141, err
    assert "Broken pipe" not in err and "Traceback" not in err, err
