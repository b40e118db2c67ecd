"""maglev_bag: rosbag2 directories with MCAP storage, without rclpy.

The recorder and player nodes (``recorder_node``, ``player_node``) are built
on this library; it can also be used alone, e.g. to write test bags or to
inspect a recording offline.
"""

from maglev_bag.errors import BagError
from maglev_bag.info import summary
from maglev_bag.metadata import BagMetadata, FileInfo, TopicInfo
from maglev_bag.msgdef import full_definition
from maglev_bag.reader import BagMessage, BagReader
from maglev_bag.reindex import reindex
from maglev_bag.writer import BagWriter

__all__ = [
    "BagError", "BagMessage", "BagMetadata", "BagReader", "BagWriter", "FileInfo", "TopicInfo",
    "full_definition", "reindex", "summary",
]
