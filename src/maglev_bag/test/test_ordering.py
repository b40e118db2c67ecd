"""The recorder's merge: topics merged by receive time, each topic in the order its reader handed it over."""

from __future__ import annotations

from maglev_bag.ordering import merge_taken


def test_a_repaired_message_keeps_its_place_in_its_topic() -> None:
    """Batch 2 of /vib was lost in transport and repaired after batch 3 arrived: received later, taken first.

    Sorting by receive time alone would write 3 before 2; the merge stamps 2 at its receive time and 3 just
    after it, and /clock interleaves by its own receive times.
    """
    last: dict[str, int] = {}
    taken = [("/vib", [(100, b"1"), (300, b"2"), (250, b"3"), (400, b"4")]),
             ("/clock", [(120, b"c1"), (310, b"c2")])]
    merged = merge_taken(taken, last)
    assert [(stamp, topic, data) for stamp, topic, data in merged] == [
        (100, "/vib", b"1"), (120, "/clock", b"c1"), (300, "/vib", b"2"), (301, "/vib", b"3"),
        (310, "/clock", b"c2"), (400, "/vib", b"4")]
    assert last == {"/vib": 400, "/clock": 310}


def test_order_holds_across_takes_and_equal_receive_times() -> None:
    """A later take continues after the topic's last stamp; equal receive times stay in take order."""
    last = {"/vib": 500}
    merged = merge_taken([("/vib", [(450, b"a"), (500, b"b"), (500, b"c")]), ("/idle", [])], last)
    assert [(stamp, data) for stamp, _topic, data in merged] == [(501, b"a"), (502, b"b"), (503, b"c")]
    assert last == {"/vib": 503}
