"""One .mcap storage file: writing as rosbag2's MCAP plugin does, and scanning it back.

Writing: profile ``ros2``, one ``ros2msg`` schema per type and one ``cdr``
channel per topic carrying ``offered_qos_profiles`` (YAML text) and
``topic_type_hash`` metadata, messages in zstd, lz4 or plain chunks with message indexes
and a summary, so both indexed readers (mcap, rosbags, rosbag2) and
streaming ones work (see :mod:`maglev_bag.mcapwriter`).

Scanning reads the file front to back instead of trusting its summary,
because a recorder killed with SIGKILL leaves no summary and possibly a
half-written chunk at the end: everything before that is still valid.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from maglev_bag import msgdef, qos
from maglev_bag.errors import BagError
from maglev_bag.mcapwriter import COMPRESSORS, MAGIC, McapWriter
from maglev_bag.metadata import FileInfo, TopicInfo

PROFILE = "ros2"
LIBRARY = "maglev_bag"
DEFAULT_CHUNK_SIZE = 768 * 1024  # rosbag2's MCAP default


def channel_metadata(topic: TopicInfo) -> dict[str, str]:
    """Channel metadata keys of rosbag2's MCAP plugin."""
    return {"offered_qos_profiles": qos.to_yaml_string(topic.offered_qos_profiles),
            "topic_type_hash": topic.type_description_hash}


class McapFile:
    """A single .mcap being written; knows its size, time span and count."""

    def __init__(self, path: Path, compression: str = "zstd", chunk_size: int = DEFAULT_CHUNK_SIZE) -> None:
        if compression not in COMPRESSORS:
            raise BagError(f"unknown compression '{compression}' (one of {', '.join(COMPRESSORS)})")
        self.path = Path(path)
        try:
            self._stream: BinaryIO = open(self.path, "xb")  # noqa: SIM115 - closed in close()
        except OSError as error:
            raise BagError(f"{self.path}: cannot create ({error.strerror})") from None
        self._writer = McapWriter(self._stream, compression, chunk_size)
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.info = FileInfo(path=self.path.name)
        self._first_ns: int | None = None
        self._last_ns = 0

    def add_topic(self, topic: TopicInfo, definition: str) -> None:
        """Register the topic's schema (once per type) and channel."""
        if topic.name in self._channels:
            return
        if topic.type not in self._schemas:
            self._schemas[topic.type] = self._writer.register_schema(
                name=topic.type, encoding=msgdef.ENCODING, data=definition.encode("utf-8"))
        self._channels[topic.name] = self._writer.register_channel(
            topic=topic.name, message_encoding=topic.serialization_format,
            schema_id=self._schemas[topic.type], metadata=channel_metadata(topic))

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self._writer.add_message(channel_id=self._channels[topic], log_time=timestamp_ns,
                                 data=data, publish_time=timestamp_ns, sequence=self.info.message_count)
        self.info.message_count += 1
        self._first_ns = timestamp_ns if self._first_ns is None else min(self._first_ns, timestamp_ns)
        self._last_ns = max(self._last_ns, timestamp_ns)

    @property
    def first_ns(self) -> int | None:
        return self._first_ns

    @property
    def size(self) -> int:
        """Bytes on disk plus the (uncompressed) chunk still in memory."""
        return self._stream.tell() + self._writer.pending_bytes

    def flush(self) -> None:
        """Close the open chunk and push it to the OS: a SIGKILL keeps it."""
        self._writer.flush()

    def close(self) -> FileInfo:
        self._writer.finish()
        self._stream.close()
        self.info.starting_time_ns = self._first_ns or 0
        self.info.duration_ns = self._last_ns - self.info.starting_time_ns if self._first_ns is not None else 0
        return self.info


@dataclass
class ScanResult:
    """What a front-to-back read of one .mcap found."""

    path: Path
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    complete: bool = False
    problem: str = ""


# Damaged input can fail anywhere in the parser (struct, zstd, lz4, utf-8, ...),
# so every exception type counts as "the valid part of the file ended here".
_READ_ERRORS = (Exception,)


def _check_magic(path: Path, stream: BinaryIO) -> None:
    head = stream.read(len(MAGIC))
    if not head:
        raise BagError(f"{path}: empty file, not an MCAP file")
    if head != MAGIC:
        raise BagError(f"{path}: not an MCAP file (bad magic)")
    stream.seek(0)


def scan(path: Path, result: ScanResult, recover: bool = False) -> Iterator[tuple[Channel, Message]]:
    """Yield every message of ``path`` in file order, filling ``result``'s schemas/channels.

    A file that ends before its footer (killed recorder) or holds a damaged
    record raises BagError, unless ``recover``: then the scan stops at the
    damage, records why in ``result.problem``, and what came before counts.
    """
    path = Path(path)
    try:
        stream = open(path, "rb")  # noqa: SIM115 - closed below
    except OSError as error:
        raise BagError(f"{path}: cannot open ({error.strerror})") from None
    with stream:
        _check_magic(path, stream)
        try:
            for record in StreamReader(stream, emit_chunks=True, record_size_limit=1 << 31).records:
                inner = breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]
                for item in inner:
                    if isinstance(item, Schema):
                        result.schemas[item.id] = item
                    elif isinstance(item, Channel):
                        result.channels[item.id] = item
                    elif isinstance(item, Message):
                        channel = result.channels.get(item.channel_id)
                        if channel is None:
                            raise McapError(f"message on unknown channel {item.channel_id}")
                        yield channel, item
                if isinstance(record, Footer):
                    result.complete = True
        except _READ_ERRORS as error:
            detail = str(error) or type(error).__name__
            result.problem = f"truncated or corrupt after {stream.tell()} bytes ({detail})"
            if not recover:
                raise BagError(f"{path}: {result.problem}; "
                               f"'ros2 bag reindex' recovers the complete messages") from None
    if not result.complete and not result.problem:
        result.problem = "no footer (file not closed)"
        if not recover:
            raise BagError(f"{path}: {result.problem}; 'ros2 bag reindex' recovers the complete messages")


def check_ends(path: Path) -> None:
    """Cheap validity check (both magics present) for tools that do not read messages."""
    try:
        with open(path, "rb") as stream:
            _check_magic(path, stream)
            stream.seek(0, 2)
            if stream.tell() < 2 * len(MAGIC):
                raise BagError(f"{path}: truncated (no footer); 'ros2 bag reindex' recovers it")
            stream.seek(-len(MAGIC), 2)
            if stream.read() != MAGIC:
                raise BagError(f"{path}: truncated (no footer); 'ros2 bag reindex' recovers it")
    except OSError as error:
        raise BagError(f"{path}: cannot open ({error.strerror or error})") from None
