"""The DN / CDN sweep: trends on a small hs77 grid, outputs, cache and resume, Dask, the ros2 command.

A small grid keeps this affordable (four 10 s cases at four entry phases,
8 s windows every 2 s): at 600 km/h over a 1 mm vertical harmonic the run-in
window's CDN, averaged over the entry phases, rises from a short wavelength
(20 m) to a long one (200 m), and at 20 m it rises with the amplitude
(1 -> 5 mm).  The full paper grid is
``ros2 run maglev_monitor sweep hs77_harmonic -o <outdir>``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path

import pytest
import yaml
from rosproc import RosProcess, pid_alive, wait_until

from maglev_monitor.comfort import COMFORT_BANDS
from maglev_monitor.rolling import CDN_SOURCE
from maglev_monitor.sweep import (
    SweepError,
    comfort_columns,
    load_grid,
    main,
    parse_grid,
    phase_statistics,
    run_grid,
    table,
)

GRID = {
    "base": {"vehicle": "hs77", "speed_kmh": 600.0, "duration": 10.0},
    # the run-in CDN's rise with wavelength is linear (the linearised twin reads the same: test_false_alarms),
    # so the packaged method does not read it; the sweep's trends are those of the band-limited DN
    "monitor": {"config": "hs77", "window": 8.0, "hop": 2.0, "method": "bandlimit"},
    "settle": 2.0,
    "entry_phases": 4,
    "statistics": ["first", "mean"],
    "families": [
        {"name": "wavelength", "vary": {"wavelength": [20.0, 200.0]}, "fixed": {"amplitude": 0.001,
                                                                                "magnet_type": "ems"}},
        {"name": "amplitude", "vary": {"amplitude": [0.001, 0.005]}, "fixed": {"wavelength": 20.0,
                                                                               "magnet_type": "ems_pm"}},
    ],
}
FIGURES = [f"{kind}_vs_{x}_{stat}.png" for stat in ("first", "mean") for x in ("wavelength", "amplitude")
           for kind in ("dn", "cdn")]


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def sweep(grid: Path, out: Path, *extra: str, capsys) -> str:
    assert main([str(grid), "-o", str(out), "--workers", "2", *extra]) == 0
    return capsys.readouterr().err


@pytest.fixture
def grid_file(tmp_path: Path) -> Path:
    path = tmp_path / "grid.yaml"
    path.write_text(yaml.safe_dump(GRID))
    return path


@pytest.mark.slow
def test_small_grid_trends_outputs_cache_and_resume(grid_file: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    log = sweep(grid_file, out, capsys=capsys)
    assert "4 cases (16 distinct runs, 4 entry phases each): 0 cached, 16 to run" in log and "[16/16]" in log
    rows = read_csv(out / "results.csv")
    by = {(r["family"], float(r["wavelength"]), float(r["amplitude"])): r for r in rows}
    short, long = by[("wavelength", 20.0, 0.001)], by[("wavelength", 200.0, 0.001)]
    assert float(short["cdn_first"]) < 0.05 and float(long["cdn_first"]) > 0.1  # run-in CDN rises with wavelength
    assert float(long["cdn_first_min"]) <= float(long["cdn_first"]) <= float(long["cdn_first_max"])
    assert float(long["cdn_first_max"]) > 1.5 * float(long["cdn_first_min"])  # why entry phases are averaged
    small, large = by[("amplitude", 20.0, 0.001)], by[("amplitude", 20.0, 0.005)]
    assert float(large["cdn_first"]) > 2 * float(small["cdn_first"])  # and rises with the amplitude
    assert all(r["runs"] == "4" and r["windows"] == "2" and r["event"] == "" for r in rows)
    bands = {name for _low, _high, name in COMFORT_BANDS}
    for r in rows:  # a comfort column per case: the carbody's weighted RMS, its band, Sperling's Wz
        assert 0.0 < float(r["comfort_vertical_rms"]) < 5.0 and float(r["sperling_vertical"]) > 0.0, r
        assert set(r["comfort_band"].split(" to ")) <= bands, r["comfort_band"]
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name
    cache = sorted((out / "cache").glob("*.json"))
    assert len(cache) == 16

    cache[0].unlink()  # an interrupted sweep: one run missing
    (out / "cache" / "junk.partial").write_text("{")  # a write cut short is not a result
    log = sweep(grid_file, out, capsys=capsys)
    assert "15 cached, 1 to run" in log and "[1/1]" in log
    again = read_csv(out / "results.csv")
    assert [dict(r, wall_s="") for r in again] == [dict(r, wall_s="") for r in rows]  # same figures
    assert "16 cached, 0 to run" in sweep(grid_file, out, capsys=capsys)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_local_results(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    grid = parse_grid({**GRID, "families": GRID["families"][:1]}, "grid.yaml")
    local = table(grid, run_grid(grid, tmp_path / "local", workers=2, stream=io.StringIO()))
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            pids = list(client.run(os.getpid).values())
        log = io.StringIO()
        remote = table(grid, run_grid(grid, tmp_path / "dask", scheduler=cluster.scheduler_address, stream=log))
    assert len(pids) == 2
    wait_until(lambda: not any(pid_alive(pid) for pid in pids), timeout=20, message="Dask workers ended")
    assert f"on Dask scheduler {cluster.scheduler_address}" in log.getvalue()
    keys = ("cdn_first", "cdn_mean", "dn_bogie_vertical_accel_first")
    assert [[r[k] for k in keys] for r in remote] == [[r[k] for k in keys] for r in local]


@pytest.mark.parametrize(("change", "message"), [
    ({"statistics": ["median"]}, "grid.yaml: statistics: expected a non-empty list"),
    ({"families": [{"name": "x", "vary": {"wavelength": []}}]}, "grid.yaml: families[0].vary.wavelength"),
    ({"families": [{"name": "x", "vary": {"wavelength": [-5.0]}, "fixed": {"amplitude": 0.001}}]},
     "grid.yaml: case 0 (family=x, amplitude=0.001, wavelength=-5.0)"),
    ({"monitor": {"config": "hs77", "window": 4.0, "hop": 8.0}}, "grid.yaml: monitor: grid monitor: hop_s"),
    ({"colour": "red"}, "grid.yaml: <top>: unknown field(s): colour"),
    ({"entry_phases": 0}, "grid.yaml: entry_phases: expected an integer from 1 to 64, got 0"),
])
def test_bad_grid_names_file_and_field(change: dict, message: str) -> None:
    with pytest.raises(SweepError) as info:
        parse_grid({**GRID, **change}, "grid.yaml")
    assert str(info.value).startswith(message), str(info.value)


def test_packaged_paper_grid_is_valid() -> None:
    grid = load_grid("hs77_harmonic")
    wavelengths = sorted({c["wavelength"] for c in grid.cases if c["family"] == "wavelength"})
    amplitudes = sorted({c["amplitude"] for c in grid.cases if c["family"] == "amplitude"})
    assert wavelengths[0] == 10.0 and wavelengths[-1] == 200.0 and amplitudes == [0.001, 0.002, 0.003, 0.004, 0.005]
    assert {c["magnet_type"] for c in grid.cases} == {"ems", "ems_pm", "ems_sc"}
    assert grid.base["speed_kmh"] == 600.0


@pytest.mark.slow
def test_ros2_run_sweep_resumes_a_finished_sweep(grid_file: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    sweep(grid_file, out, capsys=capsys)
    process = RosProcess(["ros2", "run", "maglev_monitor", "sweep", str(grid_file), "-o", str(out)])
    try:
        assert process.wait(timeout=120) == 0, process.output
    finally:
        process.stop()
    assert "16 cached, 0 to run" in process.output and "results.csv" in process.output


def _run(cdn: float, events: tuple[str, ...] = ()) -> dict:
    """A run's cached result with one window (or none, when it ended in an event)."""
    windows = [] if events else [{"end": 8.0, CDN_SOURCE: cdn, "bogie": cdn / 2}]
    return {"windows": windows, "window_s": 8.0, "events": list(events), "phase": 0.0, "wall_s": 1.0}


def test_entry_phases_are_averaged_and_an_event_in_any_run_voids_the_case() -> None:
    grid = parse_grid({**GRID, "families": [{"name": "x", "vary": {"wavelength": [50.0]},
                                              "fixed": {"amplitude": 0.001, "phase": 0.5}}]}, "grid.yaml")
    assert grid.phases(grid.cases[0]) == pytest.approx([0.5 + k * math.pi / 4 for k in range(4)])
    stats = phase_statistics([_run(0.1), _run(0.3)], settle=0.0)
    assert stats["cdn_first"] == pytest.approx(0.2) and stats["dn_bogie_first"] == pytest.approx(0.1)
    assert (stats["cdn_first_min"], stats["cdn_first_max"]) == (0.1, 0.3)
    assert phase_statistics([_run(0.1), _run(0.0, ("contact at t = 0.3 s",))], settle=0.0) == {}


def test_comfort_columns_are_the_mean_over_entry_phases_with_the_band_of_the_mean() -> None:
    def run(total: float) -> dict:
        return {**_run(0.1), "comfort": {"comfort_vertical_rms": total, "comfort_lateral_rms": 0.0,
                                         "comfort_total_rms": total, "sperling_vertical": 2.0, "sperling_lateral": 1.0}}

    row = comfort_columns([run(0.2), run(0.4)])
    assert row["comfort_total_rms"] == pytest.approx(0.3) and row["comfort_band"] == "not uncomfortable"
    assert comfort_columns([run(0.2), {**_run(0.0, ("contact",)), "comfort": {}}]) == {}
