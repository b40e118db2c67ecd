"""The monitor system tests' shared set-up: the hs77 harmonic scenarios and the monitor's command."""

from __future__ import annotations

from pathlib import Path

import yaml

from maglev_msgs.msg import CdnStatus

WINDOW, HOP, DURATION = 4.0, 1.0, 5.5
NORMAL, WARNING, CRITICAL = CdnStatus.LEVEL_NORMAL, CdnStatus.LEVEL_WARNING, CdnStatus.LEVEL_CRITICAL


def harmonic_scenario(folder: Path, wavelength: float, amplitude: float) -> Path:
    path = folder / f"hs77_{wavelength:g}m_{amplitude * 1e3:g}mm.yaml"
    path.write_text(yaml.safe_dump({
        "vehicle": "hs77", "magnet_type": "ems", "speed_kmh": 600.0, "duration": DURATION,
        "track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": wavelength,
                                  "amplitude": amplitude}]}}))
    return path


#: The run-in alarm these tests exercise the alarm path with is a linear transient (the linearised twin reads
#: the same CDN), which the packaged method rightly does not raise; the band-limited DN still does.
METHOD = "bandlimit"


def monitor_command(*params: str) -> list[str]:
    args = ["-p", f"window:={WINDOW}", "-p", f"hop:={HOP}", "-p", f"method:={METHOD}"]
    for param in params:
        args += ["-p", param]
    return ["ros2", "run", "maglev_monitor", "monitor", "--ros-args", *args]


def stamp_of(message) -> int:
    """A message header's stamp in ns."""
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
