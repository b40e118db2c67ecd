"""Writing an MCAP file: chunked, indexed and summarised, at a few microseconds per message.

A recorder of a 1 kHz control loop writes a few thousand messages a second on
a core it shares with the loop, so the per-message path is what counts:
here it is one ``struct.pack`` and two appends (the ``mcap`` package's
``Writer`` builds a record object and several small writes per message,
about 10 us). Every other record (header, schemas, channels, chunks, message
indexes, chunk indexes, statistics, summary offsets, footer) is serialized by
the ``mcap`` package's own record classes, so the layout is the one its
readers, rosbag2 and rosbags expect. Schemas and channels go to the data
section when registered and are repeated in the summary.
"""

from __future__ import annotations

import struct
import sys
import zlib
from array import array
from collections import Counter
from collections.abc import Callable
from typing import BinaryIO

import lz4.frame
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
# A Message record's opcode, length and fixed fields; its data follows.
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS = _MESSAGE.size - 9  # the length counts what follows opcode and length
_FOOTER_PREFIX = struct.Struct("<BQQQ")  # opcode, length, summary start, summary offset start: under the CRC
_MESSAGE_INDEX = struct.Struct("<BQHI")  # opcode, length, channel id, byte length of the (time, offset) pairs
COMPRESSORS: dict[str, Callable[[bytes | bytearray], bytes]] = {
    "zstd": zstandard.ZstdCompressor().compress,
    "lz4": lz4.frame.compress,
    "none": bytes,
}


class McapWriter:
    """One MCAP file being written to ``stream``; messages are chunked by ``chunk_size`` uncompressed bytes."""

    def __init__(self, stream: BinaryIO, compression: str, chunk_size: int) -> None:
        self._stream = stream
        self._compression = "" if compression == "none" else compression  # the Chunk record's name for it
        self._compress = COMPRESSORS[compression]
        self._chunk_size = chunk_size
        self._chunk = bytearray()
        self._chunk_index: dict[int, array] = {}  # channel -> log time, offset in the chunk, log time, ...
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._counts: Counter[int] = Counter()  # messages per channel
        self._span: tuple[int, int] | None = None  # first and last log time of the file

    @property
    def pending_bytes(self) -> int:
        """Uncompressed bytes of the chunk not written yet."""
        return len(self._chunk)

    def start(self, profile: str, library: str) -> None:
        self._stream.write(MAGIC)
        self._write(Header(profile=profile, library=library))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata=metadata)
        self._channels.append(channel)
        self._write(channel)
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int) -> None:
        chunk = self._chunk
        index = self._chunk_index.get(channel_id)
        if index is None:
            index = self._chunk_index[channel_id] = array("Q")
        index.append(log_time)
        index.append(len(chunk))
        chunk += _MESSAGE.pack(Opcode.MESSAGE, _MESSAGE_FIELDS + len(data), channel_id, sequence, log_time,
                               publish_time)
        chunk += data
        if len(chunk) >= self._chunk_size:
            self._write_chunk()

    def flush(self) -> None:
        """Write the open chunk (if it holds a message) and push everything to the OS."""
        self._write_chunk()
        self._stream.flush()

    def finish(self) -> None:
        """The last chunk, the data end, the summary (schemas, channels, statistics, chunk indexes) and footer."""
        self._write_chunk()
        self._write(DataEnd(data_section_crc=0))  # 0: not computed, as the mcap package's default
        summary_start = self._stream.tell()
        builder = RecordBuilder()
        groups = [(Opcode.SCHEMA, self._schemas), (Opcode.CHANNEL, self._channels),
                  (Opcode.STATISTICS, [self._statistics()]), (Opcode.CHUNK_INDEX, self._chunk_indexes)]
        offsets = []
        for opcode, records in groups:
            group_start = builder.count
            for record in records:
                record.write(builder)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + group_start,
                                         group_length=builder.count - group_start))
        summary_offset_start = summary_start + builder.count
        for offset in offsets:
            offset.write(builder)
        summary = builder.end()
        crc = zlib.crc32(_FOOTER_PREFIX.pack(Opcode.FOOTER, 20, summary_start, summary_offset_start),
                         zlib.crc32(summary))
        self._stream.write(summary)
        self._write(Footer(summary_start=summary_start, summary_offset_start=summary_offset_start, summary_crc=crc))
        self._stream.write(MAGIC)

    def _statistics(self) -> Statistics:
        first, last = self._span or (0, 0)
        return Statistics(message_count=sum(self._counts.values()), schema_count=len(self._schemas),
                          channel_count=len(self._channels), attachment_count=0, metadata_count=0,
                          chunk_count=len(self._chunk_indexes), message_start_time=first, message_end_time=last,
                          channel_message_counts=dict(sorted(self._counts.items())))

    def _write(self, record: McapRecord) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._stream.write(builder.end())

    def _write_chunk(self) -> None:
        """The open chunk as a Chunk record followed by its message indexes; recorded in the chunk index."""
        if not self._chunk_index:
            return
        records = self._chunk  # compressed and checksummed in place, not copied first
        compressed = self._compress(records)
        first = min(min(index[0::2]) for index in self._chunk_index.values())
        last = max(max(index[0::2]) for index in self._chunk_index.values())
        compression = self._compression
        chunk_start = self._stream.tell()
        self._write(Chunk(message_start_time=first, message_end_time=last, uncompressed_size=len(records),
                          uncompressed_crc=zlib.crc32(records), compression=compression, data=compressed))
        index_start = self._stream.tell()
        index_offsets = {}
        for channel_id, index in self._chunk_index.items():
            index_offsets[channel_id] = self._stream.tell()
            self._stream.write(_message_index(channel_id, index))
            self._counts[channel_id] += len(index) // 2
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=first, message_end_time=last, chunk_start_offset=chunk_start,
            chunk_length=index_start - chunk_start, message_index_offsets=index_offsets,
            message_index_length=self._stream.tell() - index_start, compression=compression,
            compressed_size=len(compressed), uncompressed_size=len(records)))
        self._span = (first, last) if self._span is None else (min(self._span[0], first), max(self._span[1], last))
        self._chunk = bytearray()
        self._chunk_index = {}


def _message_index(channel_id: int, index: array) -> bytes:
    """A MessageIndex record: its (log time, offset) pairs as little-endian uint64, as they are in memory."""
    if sys.byteorder != "little":
        index = array("Q", index)
        index.byteswap()
    pairs = index.tobytes()
    return _MESSAGE_INDEX.pack(Opcode.MESSAGE_INDEX, 6 + len(pairs), channel_id, len(pairs)) + pairs
