"""Publishers that count what they send, and subscriptions whose matches are logged.

Recorded bags are checked against what the nodes published, and an operator
reading ``/diagnostics`` wants to see message counts, so every maglev node
publishes through :class:`CountedPublisher`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rclpy.publisher import Publisher


class CountedPublisher:
    """A publisher plus the number of messages it has published."""

    def __init__(self, publisher: Publisher) -> None:
        self.publisher = publisher
        self.count = 0

    @property
    def topic_name(self) -> str:
        return self.publisher.topic_name

    def publish(self, message: Any) -> None:
        self.publisher.publish(message)
        self.count += 1

    def __getattr__(self, name: str) -> Any:  # wait_for_all_acked, get_subscription_count, ...
        return getattr(self.publisher, name)


def publish_counts(publishers: list[CountedPublisher]) -> dict[str, int]:
    """``{topic: messages published}`` in a stable order."""
    return {p.topic_name: p.count for p in sorted(publishers, key=lambda p: p.topic_name)}


def counts_text(publishers: list[CountedPublisher]) -> str:
    """The counts as one log line, e.g. ``/maglev/sensors=1000 /clock=1000``."""
    return " ".join(f"{topic}={count}" for topic, count in publish_counts(publishers).items())


class PublisherMatches:
    """Logs when a topic's reader connects to more publishers.

    A subscription exists before it is connected; only from the match on does a
    publisher's traffic arrive, so tests and operators wait for this line.
    """

    def __init__(self, logger: Any) -> None:
        self._logger = logger
        self._matched: dict[str, int] = {}

    def report(self, subscriptions: Mapping[str, Any]) -> None:
        """Log every topic of ``subscriptions`` (topic -> subscription) matched to more publishers than before."""
        for topic, subscription in subscriptions.items():
            count = subscription.get_publisher_count()
            if count > self._matched.get(topic, 0):
                self._logger.info(f"Matched {count} publisher(s) on topic '{topic}'")
            self._matched[topic] = count
