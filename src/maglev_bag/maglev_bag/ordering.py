"""The order a recorder writes what it has taken: by receive time, each topic in its own order.

A recorder stamps each message with the time the middleware received it and
writes all topics merged by that stamp. A reliable reader hands a topic's
messages over in publish order, but a sample lost in transport and repaired
(retransmitted) is received after the ones published later, so its receive
time is later than theirs. Sorting by receive time alone would then swap
them in the bag, and a reader of the bag (which goes by log time) would see
the topic out of order: a lost batch and a duplicate one. So a topic's stamps
are kept increasing in the order its messages were taken: a message received
before its predecessor is stamped 1 ns after it.
"""

from __future__ import annotations

from collections.abc import Iterable, MutableMapping

Taken = tuple[int, bytes]  # (receive time in ns, serialized message), in the order the reader handed them over


def merge_taken(taken: Iterable[tuple[str, list[Taken]]], last_stamp: MutableMapping[str, int]
                ) -> list[tuple[int, str, bytes]]:
    """(stamp, topic, data) of every taken message, all topics merged by stamp, each topic in take order.

    ``last_stamp`` holds each topic's last stamp across calls and is updated.
    """
    merged = []
    for topic, messages in taken:
        previous = last_stamp.get(topic, -1)
        for received_ns, data in messages:
            previous = max(received_ns, previous + 1)
            merged.append((previous, topic, data))
        if messages:
            last_stamp[topic] = previous
    merged.sort(key=lambda message: message[0])
    return merged
