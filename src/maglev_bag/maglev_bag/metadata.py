"""``metadata.yaml`` of a rosbag2 directory (format version 9), written and read.

``ros2 bag info`` and rosbag2 readers start from this file, so its keys,
nesting and value types follow rosbag2 exactly; the bag-level start,
duration and count are derived from the per-file entries so they can never
disagree with them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from maglev_bag import qos
from maglev_bag.errors import BagError

VERSION = 9
STORAGE_ID = "mcap"
FILENAME = "metadata.yaml"
DEFAULT_ROS_DISTRO = "kilted"


@dataclass
class TopicInfo:
    """One recorded topic and how many messages the bag holds for it."""

    name: str
    type: str
    offered_qos_profiles: list[qos.QosDict] = field(default_factory=list)
    type_description_hash: str = ""
    serialization_format: str = "cdr"
    message_count: int = 0


@dataclass
class FileInfo:
    """One storage file of the bag (path relative to the bag directory)."""

    path: str
    starting_time_ns: int = 0
    duration_ns: int = 0
    message_count: int = 0

    @property
    def end_ns(self) -> int:
        return self.starting_time_ns + self.duration_ns


@dataclass
class BagMetadata:
    """The content of metadata.yaml."""

    topics: list[TopicInfo] = field(default_factory=list)
    files: list[FileInfo] = field(default_factory=list)
    custom_data: dict[str, str] | None = None
    ros_distro: str = field(default_factory=lambda: os.environ.get("ROS_DISTRO") or DEFAULT_ROS_DISTRO)
    storage_identifier: str = STORAGE_ID
    compression_format: str = ""
    compression_mode: str = ""
    version: int = VERSION

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)

    @property
    def starting_time_ns(self) -> int:
        used = [f for f in self.files if f.message_count]
        return min((f.starting_time_ns for f in used), default=0)

    @property
    def duration_ns(self) -> int:
        used = [f for f in self.files if f.message_count]
        return max((f.end_ns for f in used), default=0) - self.starting_time_ns

    def topic(self, name: str) -> TopicInfo:
        for topic in self.topics:
            if topic.name == name:
                return topic
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """rosbag2's layout, key for key."""
        return {"rosbag2_bagfile_information": {
            "version": self.version,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": self.duration_ns},
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "message_count": self.message_count,
            "topics_with_message_count": [{
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": t.offered_qos_profiles,
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            } for t in self.topics],
            "compression_format": self.compression_format,
            "compression_mode": self.compression_mode,
            "relative_file_paths": [f.path for f in self.files],
            "files": [{
                "path": f.path,
                "starting_time": {"nanoseconds_since_epoch": f.starting_time_ns},
                "duration": {"nanoseconds": f.duration_ns},
                "message_count": f.message_count,
            } for f in self.files],
            "custom_data": self.custom_data or None,
            "ros_distro": self.ros_distro,
        }}

    @classmethod
    def from_dict(cls, data: Any) -> BagMetadata:
        """Parse; KeyError/TypeError/ValueError on a malformed document."""
        info = data["rosbag2_bagfile_information"]
        topics = [TopicInfo(
            name=entry["topic_metadata"]["name"],
            type=entry["topic_metadata"]["type"],
            serialization_format=entry["topic_metadata"].get("serialization_format", "cdr"),
            offered_qos_profiles=qos.from_yaml(entry["topic_metadata"].get("offered_qos_profiles")),
            type_description_hash=entry["topic_metadata"].get("type_description_hash", "") or "",
            message_count=int(entry["message_count"]),
        ) for entry in info.get("topics_with_message_count") or []]
        files = [FileInfo(
            path=entry["path"],
            starting_time_ns=int(entry["starting_time"]["nanoseconds_since_epoch"]),
            duration_ns=int(entry["duration"]["nanoseconds"]),
            message_count=int(entry["message_count"]),
        ) for entry in info.get("files") or []]
        if not files:  # versions before 5 list paths only
            files = [FileInfo(path=str(p)) for p in info["relative_file_paths"]]
        return cls(
            topics=topics, files=files, custom_data=info.get("custom_data") or None,
            ros_distro=str(info.get("ros_distro") or ""), storage_identifier=str(info["storage_identifier"]),
            compression_format=str(info.get("compression_format") or ""),
            compression_mode=str(info.get("compression_mode") or ""), version=int(info["version"]),
        )


def write(directory: Path, metadata: BagMetadata) -> Path:
    """Write metadata.yaml atomically: a reader never sees half a file."""
    path = Path(directory) / FILENAME
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(yaml.safe_dump(metadata.to_dict(), sort_keys=False, default_flow_style=False), encoding="utf-8")
    tmp.replace(path)
    return path


def read(directory: Path) -> BagMetadata:
    """metadata.yaml of a bag directory, or a BagError naming the file."""
    directory = Path(directory)
    if not directory.exists():
        raise BagError(f"{directory}: no such bag directory")
    if not directory.is_dir():
        raise BagError(f"{directory}: a bag is a directory (with metadata.yaml and .mcap files)")
    path = directory / FILENAME
    if not path.is_file():
        raise BagError(f"{path}: missing; if the recorder was killed, run 'ros2 bag reindex {directory}'")
    try:
        return BagMetadata.from_dict(yaml.safe_load(path.read_text(encoding="utf-8")))
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise BagError(f"{path}: not valid YAML ({type(error).__name__})") from None
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        raise BagError(f"{path}: not rosbag2 metadata (bad or missing field {error})") from None
