"""Reading a rosbag2 directory (MCAP storage) as raw serialized messages."""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from maglev_bag import metadata as meta
from maglev_bag.errors import BagError
from maglev_bag.mcapfile import ScanResult, check_ends, scan
from maglev_bag.metadata import BagMetadata, TopicInfo


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: topic, receive time (ns since epoch) and CDR bytes."""

    topic: str
    timestamp_ns: int
    data: bytes


class BagReader:
    """A bag directory opened through its metadata.yaml.

    Opening checks that every listed file exists and looks like a closed
    MCAP file, so a broken bag fails here, naming the file, and not halfway
    through a replay.
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.metadata: BagMetadata = meta.read(self.path)
        if self.metadata.storage_identifier != meta.STORAGE_ID:
            raise BagError(f"{self.path / meta.FILENAME}: storage '{self.metadata.storage_identifier}' "
                           f"is not supported (only mcap)")
        if self.metadata.compression_mode:
            raise BagError(f"{self.path / meta.FILENAME}: file/message compression "
                           f"'{self.metadata.compression_mode}' is not supported")
        for info in self.metadata.files:
            file = self.path / info.path
            if not file.is_file():
                raise BagError(f"{file}: listed in {meta.FILENAME} but missing")
            check_ends(file)

    @property
    def topics(self) -> dict[str, TopicInfo]:
        return {topic.name: topic for topic in self.metadata.topics}

    def files(self) -> list[Path]:
        return [self.path / info.path for info in self.metadata.files]

    def size(self) -> int:
        """Bytes of all storage files (``Bag size`` of ros2 bag info)."""
        return sum(file.stat().st_size for file in self.files())

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None) -> Iterator[BagMessage]:
        """Messages of the chosen topics (all when None) from ``start_ns`` on, in time order."""
        wanted = set(topics) if topics is not None else None
        streams = [_file_messages(file, wanted, start_ns) for file in self.files()]
        yield from heapq.merge(*streams, key=lambda message: message.timestamp_ns)


def _file_messages(path: Path, topics: set[str] | None, start_ns: int | None) -> Iterator[BagMessage]:
    for channel, message in scan(path, ScanResult(path)):
        if topics is not None and channel.topic not in topics:
            continue
        if start_ns is not None and message.log_time < start_ns:
            continue
        yield BagMessage(channel.topic, message.log_time, message.data)
