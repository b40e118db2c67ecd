"""Writing a rosbag2 directory: .mcap files split by size or duration, plus metadata.yaml.

Layout as ``ros2 bag record`` makes it: ``<bag>/<bag>_<n>.mcap`` and
``<bag>/metadata.yaml``. Every split file is self-contained (it repeats the
schemas and channels of all topics), so each one can be read alone.
metadata.yaml is rewritten whenever a file is closed, so after a crash at
most the last file needs ``reindex``.
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType

from maglev_bag import metadata as meta
from maglev_bag.errors import BagError
from maglev_bag.mcapfile import DEFAULT_CHUNK_SIZE, McapFile
from maglev_bag.metadata import BagMetadata, TopicInfo


class BagWriter:
    """Writes raw (already serialized) messages to a new bag directory.

    ``max_bag_size`` (bytes) and ``max_bag_duration_ns`` of 0 mean no split.
    """

    def __init__(
        self,
        path: Path | str,
        max_bag_size: int = 0,
        max_bag_duration_ns: int = 0,
        compression: str = "zstd",
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        custom_data: dict[str, str] | None = None,
    ) -> None:
        self.path = Path(path)
        if max_bag_size < 0:
            raise BagError(f"max_bag_size must be >= 0 bytes, got {max_bag_size}")
        if max_bag_duration_ns < 0:
            raise BagError(f"max_bag_duration must be >= 0, got {max_bag_duration_ns} ns")
        if self.path.exists():
            raise BagError(f"{self.path}: output folder already exists")
        try:
            self.path.mkdir(parents=True)
        except OSError as error:
            raise BagError(f"{self.path}: cannot create ({error.strerror})") from None
        self._max_size = max_bag_size
        self._max_duration = max_bag_duration_ns
        self._compression = compression
        self._chunk_size = min(chunk_size, max(4096, max_bag_size // 4)) if max_bag_size else chunk_size
        self.metadata = BagMetadata(custom_data=custom_data)
        self._topics: dict[str, TopicInfo] = {}
        self._definitions: dict[str, str] = {}
        self._file: McapFile | None = None
        self._open_file()

    # -- topics and messages -------------------------------------------------

    def add_topic(self, topic: TopicInfo, definition: str) -> None:
        """Declare a topic before writing to it; ``definition`` is its full ros2msg text."""
        if topic.name in self._topics:
            return
        topic.message_count = 0
        self._topics[topic.name] = topic
        self._definitions[topic.type] = definition
        self.metadata.topics.append(topic)
        self._current().add_topic(topic, definition)

    def has_topic(self, name: str) -> bool:
        return name in self._topics

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        """Append one serialized message, starting a new file first if a limit is reached."""
        info = self._topics.get(topic)
        if info is None:
            raise BagError(f"{self.path}: topic '{topic}' was not added before writing")
        if self._must_split(timestamp_ns):
            self._split()
        self._current().write(topic, timestamp_ns, data)
        info.message_count += 1

    def flush(self) -> None:
        """Make everything written so far survive a SIGKILL of this process."""
        if self._file is not None:
            self._file.flush()

    def close(self) -> BagMetadata:
        """Finish the open file and write the final metadata.yaml."""
        if self._file is not None:
            self._close_file()
        return self.metadata

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # -- files ---------------------------------------------------------------

    def _current(self) -> McapFile:
        if self._file is None:
            raise BagError(f"{self.path}: bag already closed")
        return self._file

    def _open_file(self) -> None:
        index = len(self.metadata.files)
        self._file = McapFile(self.path / f"{self.path.name}_{index}.mcap", self._compression, self._chunk_size)
        self.metadata.files.append(self._file.info)
        for topic in self._topics.values():
            self._file.add_topic(topic, self._definitions[topic.type])

    def _close_file(self) -> None:
        assert self._file is not None
        self._file.close()
        self._file = None
        meta.write(self.path, self.metadata)

    def _must_split(self, timestamp_ns: int) -> bool:
        current = self._current()
        if not current.info.message_count:
            return False
        if self._max_size and current.size >= self._max_size:
            return True
        first = current.first_ns
        return bool(self._max_duration and first is not None and timestamp_ns - first >= self._max_duration)

    def _split(self) -> None:
        self._close_file()
        self._open_file()
