"""The set-up prints one line per step; the tools' output goes to a log file.

The step runner (scripts/setup_lib.sh) is driven with fake steps, so nothing
is installed; one test runs the real `./dev setup`, whose steps are all
skipped on a set-up worktree.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

from rosproc import REPO

LIB = REPO / "scripts" / "setup_lib.sh"
NOISE = 40  # lines a fake step prints on each of stdout and stderr
TIME = r"\d+\.\d s"

FAKE_STEPS = f"""
noisy() {{ for i in $(seq {NOISE}); do echo "tool says $i"; echo "tool warns $i" >&2; done; }}
failing() {{ for i in $(seq 100); do echo "build line $i"; done; false; echo "ran on after the failure"; }}
never() {{ false; }}
always() {{ true; }}
"""


def run_steps(tmp_path: Path, steps: str, **env: str) -> tuple[subprocess.CompletedProcess[str], str]:
    """Runs `steps` (bash, after the fake steps) with the library sourced under
    `set -euo pipefail`, as scripts/setup.sh does; returns the result and the log."""
    script = f'set -euo pipefail\nsource "{LIB}"\nsetup_log_open "{tmp_path}/logs"\n{FAKE_STEPS}\n{steps}\n'
    clean = {k: v for k, v in os.environ.items() if not k.startswith("SETUP_")}
    result = subprocess.run(
        ["bash", "-c", script], env={**clean, "SETUP_TOTAL": "3", **env}, capture_output=True, text=True, timeout=60
    )
    logs = sorted((tmp_path / "logs").glob("setup-*.log"))
    assert len(logs) == 1, logs
    return result, logs[0].read_text()


def test_a_noisy_step_prints_one_line_with_its_time_and_logs_the_output(tmp_path: Path) -> None:
    result, log = run_steps(tmp_path, 'run_step 1 "a noisy step" never noisy\necho after')
    assert result.returncode == 0, result.stderr
    assert re.fullmatch(rf"\[setup 1/3\] a noisy step \.\.\.\.* {TIME}\nafter\n", result.stdout), result.stdout
    assert result.stderr == ""
    for i in (1, NOISE):
        assert f"tool says {i}\n" in log and f"tool warns {i}\n" in log


def test_a_failing_step_shows_the_log_tail_and_path_and_fails(tmp_path: Path) -> None:
    result, log = run_steps(tmp_path, 'run_step 2 "a failing step" never failing\necho "next step"')
    assert result.returncode == 1
    assert re.fullmatch(rf"\[setup 2/3\] a failing step \.\.\.\.* FAILED after {TIME} \(exit 1\)\n", result.stdout)
    # `set -e` holds inside the step; the script stops at the failing step
    assert "ran on after the failure" not in log and "next step" not in result.stdout
    tail = [line for line in result.stderr.splitlines() if "build line" in line]
    assert [line.split()[-1] for line in tail] == [str(i) for i in range(71, 101)]  # the last 30 lines
    assert str(tmp_path / "logs" / "setup-") in result.stderr


def test_an_unchanged_step_prints_one_line_and_does_not_run(tmp_path: Path) -> None:
    result, log = run_steps(tmp_path, 'run_step 3 "an unchanged step" always noisy')
    assert result.returncode == 0, result.stderr
    assert re.fullmatch(rf"\[setup 3/3\] an unchanged step \.\.\. up to date, {TIME}\n", result.stdout)
    assert "tool says" not in log


def test_a_long_step_shows_a_dot_per_interval_on_its_line(tmp_path: Path) -> None:
    result, _ = run_steps(tmp_path, 'run_step 1 "a long step" never sleep 2.5', SETUP_DOT_SECONDS="1")
    assert result.returncode == 0, result.stderr
    dots = re.fullmatch(rf"\[setup 1/3\] a long step \.\.\.(\.*) {TIME}\n", result.stdout)
    assert dots and len(dots.group(1)) >= 2, result.stdout  # the clock decides, not the polls


def test_verbose_shows_the_output_on_the_terminal_too(tmp_path: Path) -> None:
    result, log = run_steps(tmp_path, 'run_step 1 "a noisy step" never noisy', SETUP_VERBOSE="1")
    assert result.returncode == 0, result.stderr
    assert f"tool says {NOISE}" in result.stdout and f"tool warns {NOISE}" in result.stdout
    assert f"tool says {NOISE}" in log


STEP_LINE = re.compile(rf"\[setup [1-5]/5\] .+ \.\.\.\.* (up to date, )?{TIME}")
READY_LINE = re.compile(rf"\[setup\] ready in {TIME} \(log: (log/setup-[^)]+\.log)\);.*")


def dev_setup() -> tuple[list[str], Path]:
    """Runs `./dev setup`; returns its stdout lines (which must all be step
    lines or the ready line) and the log file it names."""
    env = {k: v for k, v in os.environ.items() if k != "MAGLEV_SETUP_VERBOSE"}
    result = subprocess.run(
        [str(REPO / "dev"), "setup"], cwd=REPO, env=env, capture_output=True, text=True, timeout=3600
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stderr == ""
    lines = result.stdout.splitlines()
    assert len(lines) == 6 and all(STEP_LINE.fullmatch(line) for line in lines[:5]), result.stdout
    ready = READY_LINE.fullmatch(lines[5])
    assert ready, lines[5]
    return lines, REPO / ready.group(1)


def test_dev_setup_twice_prints_only_step_lines_and_skips_every_step() -> None:
    dev_setup()  # builds what changed, if anything did
    lines, log = dev_setup()
    assert all("up to date" in line for line in lines[:5]), lines
    assert log.read_text().count("(up to date, skipped)") == 5
