"""The one exception of the bag library."""

from __future__ import annotations


class BagError(Exception):
    """A bag that cannot be written or read; the text names the file and says why.

    Command-line tools print it as it is, so it must be meant for the user.
    """
