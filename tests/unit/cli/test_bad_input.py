"""Every class of bad command-line input: exit status 2, one line naming it."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys

import pytest

from delaystab import cli

from ...bad_inputs import BAD_CLI


def cli_error(argv: str, capsys) -> tuple[int, str, str]:
    """Run ``python -m delaystab ARGV`` in-process: (status, stdout, stderr)."""
    try:
        code = cli.main(shlex.split(argv))
    except SystemExit as exc:  # argparse
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize(
    ("what", "argv", "named"), BAD_CLI, ids=[b[0] for b in BAD_CLI]
)
def test_bad_input_exits_2_with_one_line_naming_it(what, argv, named, capsys):
    code, out, err = cli_error(argv, capsys)
    assert code == 2, (argv, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert named in lines[0], lines[0]
    assert out == ""


def test_scan_points_help_and_error_say_the_same_range(capsys):
    code, _, err = cli_error(
        "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --scan-points 1", capsys
    )
    assert code == 2 and "2..100000" in err
    with pytest.raises(SystemExit):
        cli.main(["tau-e-max", "--help"])
    assert "2..100000" in capsys.readouterr().out


def test_a_traceback_never_reaches_the_user():
    """The real process, as a user runs it, on inputs that used to crash."""
    for argv in (
        "area --tau-b 0.2 --tau-e 1e-9 --kpb 2.13 --kdb 0.69",
        "area --tau-b 0.2 --tau-e 0.1 --kpb 1e12 --kdb 1e12",
        "boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --out /proc/b.nc",
    ):
        out = subprocess.run(
            [sys.executable, "-m", "delaystab", *shlex.split(argv)],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert out.returncode == 2, argv
        assert "Traceback" not in out.stderr, out.stderr


def test_rightmost_says_whether_its_verdict_is_verified(capsys):
    base = "rightmost --tau-b 0.23 --kpb 2.13 --kdb 0.69 --tau-e 0.055"
    code, out, _ = cli_error(f"{base} --kpe 1905.1 --kde 702.3", capsys)
    assert code == 0
    assert ": stable (argument principle: 0 root(s) with Re > 0" in out
    assert "flagged: the rightmost Galerkin eigenvalue was spurious" in out
    code, out, _ = cli_error(f"{base} --kpe 1905.1 --kde 702.3 --json", capsys)
    data = json.loads(out)
    assert data["flagged"] is True and data["verified"] is True
    assert data["verdict"] == "stable" and data["unstable_roots"] == 0
    # too few modes: the Galerkin root is not a root of Delta; no verdict is given
    argv = (
        "rightmost --tau-b 0.2 --kpb 1.8 --kdb 1.0 --tau-e 0.1 --kpe 42.16224 "
        "--kde -159.29653 --modes 4"
    )
    code, out, _ = cli_error(argv, capsys)
    assert code == 0
    assert ": unverified -- NOT VERIFIED: Newton did not converge" in out
    assert "the engine's verdict would be" in out
    code, out, _ = cli_error(argv + " --json", capsys)
    data = json.loads(out)
    assert data["verdict"] == "unverified" and data["verified"] is False
