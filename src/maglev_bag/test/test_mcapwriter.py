"""The MCAP writer's indexes, checked against the bytes they point at.

The readers of the round-trip tests use the summary's chunk indexes; the
message indexes, which rosbag2's reader uses to seek within a chunk, are
checked here record by record.
"""

from __future__ import annotations

import io
import struct
import zlib

import lz4.frame
import pytest
import zstandard
from mcap.reader import make_reader

from maglev_bag.mcapwriter import McapWriter

RECORD = struct.Struct("<BQ")  # opcode, length
CHUNK_HEAD = struct.Struct("<QQQII")  # start, end, uncompressed size, crc, length of the compression name
MESSAGE = struct.Struct("<BQHIQQ")
DECOMPRESS = {"zstd": lambda data, size: zstandard.decompress(data, size),
              "lz4": lambda data, _: lz4.frame.decompress(data), "": lambda data, _: bytes(data)}


def written(compression: str) -> bytes:
    """Two channels, the second registered mid-chunk, small chunks and a flush in between."""
    stream = io.BytesIO()
    writer = McapWriter(stream, compression, chunk_size=4096)
    writer.start("ros2", "test")
    schema = writer.register_schema("pkg/msg/A", "ros2msg", b"float64 x")
    first = writer.register_channel("/a", "cdr", schema, {"k": "v"})
    for step in range(300):
        writer.add_message(first, 1000 + 2 * step, bytes([step % 256]) * 50, 1000 + 2 * step, step)
        if step == 100:
            second = writer.register_channel("/b", "cdr", schema, {})
        if step > 100:
            writer.add_message(second, 1001 + 2 * step, b"yy" * 20, 1001 + 2 * step, step)
        if step == 200:
            writer.flush()
    writer.finish()
    return stream.getvalue()


def chunk_records(data: bytes, offset: int) -> tuple[int, int, str, bytes]:
    """(start, end, compression, uncompressed records) of the Chunk record at ``offset``; checks size and CRC."""
    opcode, _length = RECORD.unpack_from(data, offset)
    assert opcode == 0x06
    start, end, size, crc, name_length = CHUNK_HEAD.unpack_from(data, offset + RECORD.size)
    at = offset + RECORD.size + CHUNK_HEAD.size
    compression = data[at:at + name_length].decode()
    (records_length,) = struct.unpack_from("<Q", data, at + name_length)
    records = DECOMPRESS[compression](data[at + name_length + 8:at + name_length + 8 + records_length], size)
    assert (len(records), zlib.crc32(records)) == (size, crc)
    return start, end, compression, records


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_every_message_index_entry_points_at_its_message_and_the_summary_counts_them(compression: str) -> None:
    data = written(compression)
    summary = make_reader(io.BytesIO(data)).get_summary()
    statistics = summary.statistics
    assert (statistics.message_count, statistics.channel_message_counts) == (499, {1: 300, 2: 199})
    assert (statistics.message_start_time, statistics.message_end_time) == (1000, 1599)
    assert statistics.chunk_count == len(summary.chunk_indexes) > 2
    indexed = 0
    for chunk_index in summary.chunk_indexes:
        start, end, name, records = chunk_records(data, chunk_index.chunk_start_offset)
        assert name == chunk_index.compression == ("" if compression == "none" else compression)
        assert (start, end) == (chunk_index.message_start_time, chunk_index.message_end_time)
        index_bytes = 0
        for channel_id, offset in chunk_index.message_index_offsets.items():
            opcode, length = RECORD.unpack_from(data, offset)
            recorded_channel, pairs_length = struct.unpack_from("<HI", data, offset + RECORD.size)
            assert (opcode, recorded_channel, length) == (0x07, channel_id, 6 + pairs_length)
            index_bytes += RECORD.size + length
            for pair in range(pairs_length // 16):
                log_time, at = struct.unpack_from("<QQ", data, offset + RECORD.size + 6 + 16 * pair)
                op, _length, channel, _sequence, message_time, _publish = MESSAGE.unpack_from(records, at)
                assert (op, channel, message_time) == (0x05, channel_id, log_time) and start <= log_time <= end
                indexed += 1
        assert index_bytes == chunk_index.message_index_length
    assert indexed == 499
