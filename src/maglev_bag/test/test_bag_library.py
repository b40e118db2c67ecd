"""Round trips, schemas, splitting, reindexing and error reporting of the bag library."""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader as RosbagsReader

from maglev_bag import BagError, BagReader, BagWriter, TopicInfo, msgdef, qos, reindex, summary
from maglev_bag.mcapfile import MAGIC

T0 = 1_767_268_800_000_000_000  # ns since epoch
STRING = "std_msgs/msg/String"
DN_ARRAY = "maglev_msgs/msg/DnArray"


def string_msg(typestore, text: str) -> bytes:
    cls = typestore.types[STRING]
    return bytes(typestore.serialize_cdr(cls(data=text), STRING))


def dn_array_msg(typestore, step: int) -> bytes:
    t = typestore.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=step, nanosec=5), frame_id="veh")
    channel = t["maglev_msgs/msg/ChannelDn"](name="carbody_vertical", dn=0.1 * step, valid=True, reason="", imf_count=3,
                                             status=0, raw_dn=0.1 * step)
    return bytes(typestore.serialize_cdr(t[DN_ARRAY](header=header, window_length=2.0, channels=[channel]), DN_ARRAY))


def write_bag(path: Path, typestore, definition, count: int = 20, **options) -> BagWriter:
    """A bag with a volatile String topic and a latched DnArray topic, ``count`` messages each."""
    writer = BagWriter(path, **options)
    writer.add_topic(TopicInfo("/chatter", STRING, [qos.profile()], "RIHS01_abc"), definition(STRING))
    writer.add_topic(TopicInfo("/dn", DN_ARRAY, [qos.LATCHED]), definition(DN_ARRAY))
    for i in range(count):
        writer.write("/chatter", T0 + i * 10_000_000, string_msg(typestore, f"hello {i}"))
        writer.write("/dn", T0 + i * 10_000_000 + 1, dn_array_msg(typestore, i))
    return writer


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_round_trip_reads_back_identical_bytes_with_all_three_readers(tmp_path, typestore, definition,
                                                                      compression) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, compression=compression).close()
    with open(bag / "bag_0.mcap", "rb") as stream:
        chunks = [r.compression for r in StreamReader(stream, emit_chunks=True).records if isinstance(r, Chunk)]
    assert chunks and set(chunks) == {"" if compression == "none" else compression}

    ours = list(BagReader(bag).messages())
    assert [m.topic for m in ours[:4]] == ["/chatter", "/dn", "/chatter", "/dn"]
    assert ours[2].data == string_msg(typestore, "hello 1") and ours[2].timestamp_ns == T0 + 10_000_000

    with open(bag / "bag_0.mcap", "rb") as stream:
        decoded = [(c.topic, m) for _s, c, _r, m in make_reader(
            stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
    assert len(decoded) == 40
    assert decoded[0][1].data == "hello 0"
    assert decoded[3][1].channels[0].name == "carbody_vertical" and decoded[3][1].header.stamp.sec == 1

    with RosbagsReader(bag) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == {"/chatter": 20, "/dn": 20}
        rows = list(reader.messages())
        message = typestore.deserialize_cdr(rows[5][2], rows[5][0].msgtype)
        assert message.header.stamp.sec == 2 and message.channels[0].dn == pytest.approx(0.2)
        dn = next(c for c in reader.connections if c.topic == "/dn")
        assert dn.ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"


def test_schemas_embed_nested_definitions_and_channels_carry_qos(tmp_path, typestore, definition) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=2).close()
    with open(bag / "bag_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary_ = reader.get_summary()
    schemas = {s.name: s for s in summary_.schemas.values()}
    assert {s.encoding for s in schemas.values()} == {"ros2msg"}
    text = schemas[DN_ARRAY].data.decode()
    for nested in ("maglev_msgs/ChannelDn", "std_msgs/Header", "builtin_interfaces/Time"):
        assert f"{'=' * 80}\nMSG: {nested}\n" in text
    channels = {c.topic: c for c in summary_.channels.values()}
    assert channels["/dn"].message_encoding == "cdr"
    assert yaml.safe_load(channels["/dn"].metadata["offered_qos_profiles"])[0]["durability"] == "transient_local"
    assert channels["/chatter"].metadata["topic_type_hash"] == "RIHS01_abc"


def test_metadata_has_rosbag2_v9_layout(tmp_path, typestore, definition) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=3).close()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["bag_0.mcap"]
    assert info["message_count"] == 6
    assert info["starting_time"] == {"nanoseconds_since_epoch": T0}
    assert info["duration"] == {"nanoseconds": 20_000_001}
    assert info["files"][0]["message_count"] == 6
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] is None and info["ros_distro"]
    chatter = info["topics_with_message_count"][0]
    assert chatter["message_count"] == 3
    assert chatter["topic_metadata"]["serialization_format"] == "cdr"
    assert chatter["topic_metadata"]["type_description_hash"] == "RIHS01_abc"
    assert chatter["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "reliable"


@pytest.mark.parametrize("options", [{"max_bag_size": 6_000}, {"max_bag_duration_ns": 50_000_000}])
def test_split_files_are_each_complete_and_together_hold_everything(tmp_path, typestore, definition, options) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=200, **options).close()
    reader = BagReader(bag)
    files = reader.files()
    assert len(files) > 2
    assert [f.name for f in files] == [f"bag_{i}.mcap" for i in range(len(files))]
    assert reader.metadata.message_count == 400 == len(list(reader.messages()))
    for info in reader.metadata.files:
        with open(bag / info.path, "rb") as stream:
            summary_ = make_reader(stream).get_summary()
        assert summary_.statistics.message_count == info.message_count > 0
        assert {c.topic for c in summary_.channels.values()} == {"/chatter", "/dn"}
        if "max_bag_duration_ns" in options:
            assert info.duration_ns < options["max_bag_duration_ns"]
        else:
            assert (bag / info.path).stat().st_size < 2 * options["max_bag_size"]
    with RosbagsReader(bag) as rosbags_reader:
        assert sum(1 for _ in rosbags_reader.messages()) == 400


def kill_mid_recording(path: Path, typestore, definition, flushed: int) -> None:
    """What SIGKILL leaves: ``flushed`` messages per topic on disk, half a chunk after them."""
    writer = write_bag(path, typestore, definition, count=flushed)
    writer.flush()
    on_disk = (path / "bag_0.mcap").read_bytes()
    for i in range(flushed, flushed + 50):
        writer.write("/chatter", T0 + i * 10_000_000, string_msg(typestore, f"late {i}"))
    writer.flush()
    partial = (path / "bag_0.mcap").read_bytes()[:len(on_disk) + 200]
    writer.close()
    shutil.rmtree(path)
    path.mkdir()
    (path / "bag_0.mcap").write_bytes(partial)


def test_reindex_after_kill_recovers_every_complete_message(tmp_path, typestore, definition) -> None:
    bag = tmp_path / "bag"
    kill_mid_recording(bag, typestore, definition, flushed=30)
    with pytest.raises(BagError, match="metadata.yaml: missing.*reindex"):
        BagReader(bag)

    metadata, reports = reindex(bag)
    assert reports[0].repaired and "truncated" in reports[0].problem
    assert metadata.message_count == 60
    assert {t.name: t.message_count for t in metadata.topics} == {"/chatter": 30, "/dn": 30}
    assert qos.all_have(metadata.topic("/dn").offered_qos_profiles, "durability", "transient_local")
    assert metadata.topic("/dn").type == DN_ARRAY
    messages = list(BagReader(bag).messages())
    assert messages[-2].data == string_msg(typestore, "hello 29")
    with RosbagsReader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == 60
    with open(bag / "bag_0.mcap", "rb") as stream:
        assert sum(1 for _ in make_reader(stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages()) == 60


def test_reindex_of_a_file_cut_anywhere_keeps_a_prefix_of_the_messages(tmp_path, typestore, definition) -> None:
    source = tmp_path / "source"
    write_bag(source, typestore, definition, count=100, chunk_size=2048).close()
    original = [(m.topic, m.data) for m in BagReader(source).messages()]
    data = (source / "source_0.mcap").read_bytes()
    recovered_counts = []
    for cut in (len(MAGIC) + 40, len(data) // 3, len(data) // 2, len(data) - 40):
        bag = tmp_path / f"cut{cut}"
        bag.mkdir()
        (bag / "cut_0.mcap").write_bytes(data[:cut])
        metadata, _ = reindex(bag)
        got = [(m.topic, m.data) for m in BagReader(bag).messages()]
        assert got == original[:len(got)] and metadata.message_count == len(got)
        recovered_counts.append(len(got))
    assert recovered_counts == sorted(recovered_counts)
    assert recovered_counts[-1] == len(original) and 0 < recovered_counts[1] < len(original)


def test_reindex_of_an_intact_bag_changes_nothing_but_metadata(tmp_path, typestore, definition) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=10, max_bag_size=1500).close()
    before = yaml.safe_load((bag / "metadata.yaml").read_text())
    sizes = {p.name: p.stat().st_size for p in bag.glob("*.mcap")}
    (bag / "metadata.yaml").unlink()
    _, reports = reindex(bag)
    assert not any(r.repaired for r in reports)
    assert {p.name: p.stat().st_size for p in bag.glob("*.mcap")} == sizes
    assert yaml.safe_load((bag / "metadata.yaml").read_text()) == before


def test_broken_input_raises_bag_error_naming_the_file(tmp_path, typestore, definition) -> None:
    with pytest.raises(BagError, match="no such bag directory"):
        BagReader(tmp_path / "absent")
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=5).close()
    mcap_file = bag / "bag_0.mcap"
    good = mcap_file.read_bytes()

    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9}\n")
    with pytest.raises(BagError, match=r"metadata.yaml: not rosbag2 metadata"):
        BagReader(bag)
    (bag / "metadata.yaml").write_text("a: [unclosed\n")
    with pytest.raises(BagError, match=r"metadata.yaml: not valid YAML"):
        BagReader(bag)
    reindex(bag)

    mcap_file.write_bytes(b"garbage!" + good[8:])
    with pytest.raises(BagError, match=r"bag_0.mcap: not an MCAP file"):
        BagReader(bag)
    mcap_file.write_bytes(good[: len(good) // 2])
    with pytest.raises(BagError, match=r"bag_0.mcap: truncated.*reindex"):
        BagReader(bag)
    chunk = make_reader(io.BytesIO(good)).get_summary().chunk_indexes[0]
    corrupted = bytearray(good)
    corrupted[chunk.chunk_start_offset + chunk.chunk_length - 10] ^= 0xFF  # chunk CRC no longer matches
    mcap_file.write_bytes(bytes(corrupted))
    with pytest.raises(BagError, match=r"bag_0.mcap: truncated or corrupt"):
        list(BagReader(bag).messages())
    mcap_file.unlink()
    with pytest.raises(BagError, match=r"bag_0.mcap: listed in metadata.yaml but missing"):
        BagReader(bag)
    with pytest.raises(BagError, match="no .mcap files"):
        reindex(bag)


def test_writer_refuses_an_existing_directory_and_unknown_topics(tmp_path, definition) -> None:
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path)
    writer = BagWriter(tmp_path / "bag")
    with pytest.raises(BagError, match="topic '/nope' was not added"):
        writer.write("/nope", T0, b"\0\1\0\0")
    writer.close()
    with pytest.raises(BagError, match="max_bag_size"):
        BagWriter(tmp_path / "other", max_bag_size=-1)


def test_definitions_follow_dependencies_but_not_constants(definition) -> None:
    text = definition("maglev_msgs/msg/CdnAlarm")
    assert text.count("MSG: ") == 2  # std_msgs/Header and builtin_interfaces/Time
    assert msgdef.dependencies("uint8 LEVEL_NORMAL=0\nstring[<=3] names\nChannelDn[2] c\n", "maglev_msgs") == \
        [("maglev_msgs", "ChannelDn")]
    with pytest.raises(BagError, match="no definition of nope_msgs/msg/Thing"):
        msgdef.full_definition("nope_msgs/msg/Thing", msgdef.ament_finder([]))


def test_info_summary_has_ros2_bag_info_layout(tmp_path, typestore, definition) -> None:
    bag = tmp_path / "bag"
    write_bag(bag, typestore, definition, count=3).close()
    lines = summary(bag).splitlines()
    assert lines[1] == "Files:             bag_0.mcap"
    assert lines[2].startswith("Bag size:          ") and lines[2].endswith("KiB")
    assert "Storage id:        mcap" in lines
    assert "Duration:          0.020s" in lines
    assert "Messages:          6" in lines
    fmt = "Serialization Format: cdr"
    assert f"Topic information: Topic: /chatter | Type: std_msgs/msg/String | Count: 3 | {fmt}" in lines
    assert f"                   Topic: /dn | Type: maglev_msgs/msg/DnArray | Count: 3 | {fmt}" in lines
