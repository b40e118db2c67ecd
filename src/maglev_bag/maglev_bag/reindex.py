"""``reindex``: rebuild metadata.yaml from the .mcap files of a bag directory.

A recorder killed with SIGKILL leaves its last .mcap without summary and
footer (possibly with half a chunk at the end) and metadata.yaml missing or
stale. Reindexing scans every file front to back; a file that is not
complete is rewritten, atomically, with every complete message it held, so
that all MCAP readers open it again; then metadata.yaml is written from
what the files really contain.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel

from maglev_bag import metadata as meta
from maglev_bag import qos
from maglev_bag.errors import BagError
from maglev_bag.mcapfile import McapFile, ScanResult, scan
from maglev_bag.metadata import BagMetadata, FileInfo, TopicInfo


@dataclass
class FileReport:
    """What reindex did with one file."""

    path: Path
    messages: int
    repaired: bool
    problem: str = ""


def _split_index(path: Path) -> tuple[int, str]:
    match = re.search(r"_(\d+)$", path.stem)
    return (int(match.group(1)) if match else -1, path.name)


def storage_files(directory: Path) -> list[Path]:
    """The .mcap files of a bag, in split order (``bag_2`` before ``bag_10``)."""
    return sorted(directory.glob("*.mcap"), key=_split_index)


def _topic_of(channel: Channel, scanned: ScanResult) -> TopicInfo:
    schema = scanned.schemas.get(channel.schema_id)
    try:
        profiles = qos.from_yaml(channel.metadata.get("offered_qos_profiles"))
    except ValueError:
        profiles = []
    return TopicInfo(name=channel.topic, type=schema.name if schema else "",
                     serialization_format=channel.message_encoding, offered_qos_profiles=profiles,
                     type_description_hash=channel.metadata.get("topic_type_hash", ""))


class _Reindexer:
    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.topics: dict[str, TopicInfo] = {}
        self.reports: list[FileReport] = []
        self.files: list[FileInfo] = []

    def add_file(self, path: Path) -> None:
        scanned = ScanResult(path)
        repaired: Path | None = None
        counts: dict[str, int] = {}
        info = FileInfo(path=path.name)
        first, last = None, 0
        for channel, message in scan(path, scanned, recover=True):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            first = message.log_time if first is None else min(first, message.log_time)
            last = max(last, message.log_time)
            info.message_count += 1
        if not scanned.complete:
            repaired = self._rewrite(path)
        info.starting_time_ns = first or 0
        info.duration_ns = last - first if first is not None else 0
        for channel in scanned.channels.values():
            topic = self.topics.setdefault(channel.topic, _topic_of(channel, scanned))
            topic.message_count += counts.get(channel.topic, 0)
        self.files.append(info)
        self.reports.append(FileReport(path, info.message_count, repaired is not None, scanned.problem))

    def _rewrite(self, path: Path) -> Path:
        """Copy the complete messages into a closed file, then replace the original."""
        tmp = path.with_name(path.name + ".reindex")
        tmp.unlink(missing_ok=True)
        scanned = ScanResult(path)
        out = McapFile(tmp)
        try:
            for channel, message in scan(path, scanned, recover=True):
                topic = _topic_of(channel, scanned)
                schema = scanned.schemas.get(channel.schema_id)
                out.add_topic(topic, schema.data.decode("utf-8") if schema else "")
                out.write(channel.topic, message.log_time, message.data)
            for channel in scanned.channels.values():  # topics without messages stay listed
                schema = scanned.schemas.get(channel.schema_id)
                out.add_topic(_topic_of(channel, scanned), schema.data.decode("utf-8") if schema else "")
        finally:
            out.close()
        tmp.replace(path)
        return path


def reindex(directory: Path | str) -> tuple[BagMetadata, list[FileReport]]:
    """Repair incomplete .mcap files and write metadata.yaml; returns it and a per-file report."""
    directory = Path(directory)
    if not directory.is_dir():
        raise BagError(f"{directory}: no such bag directory")
    files = storage_files(directory)
    if not files:
        raise BagError(f"{directory}: no .mcap files to reindex")
    work = _Reindexer(directory)
    for path in files:
        work.add_file(path)
    previous = _previous_metadata(directory)
    result = BagMetadata(topics=list(work.topics.values()), files=work.files,
                         custom_data=previous.custom_data if previous else None)
    if previous and previous.ros_distro:
        result.ros_distro = previous.ros_distro
    meta.write(directory, result)
    return result, work.reports


def _previous_metadata(directory: Path) -> BagMetadata | None:
    try:
        return meta.read(directory)
    except BagError:
        return None
