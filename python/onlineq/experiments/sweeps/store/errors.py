"""The errors of the results store: every one is a `StoreError` with a one-line message."""

from __future__ import annotations

__all__ = [
    "LayoutError",
    "NotAStoreError",
    "StoreError",
    "StoreMismatchError",
    "StoreVersionError",
]


class StoreError(RuntimeError):
    """A results store that cannot be used as asked."""


class NotAStoreError(StoreError):
    """The directory is not an onlineq results store."""


class StoreVersionError(StoreError):
    """The store was written in another, incompatible store format version."""


class StoreMismatchError(StoreError):
    """The directory holds the store of a different sweep."""


class LayoutError(StoreError):
    """A store entry that is not what it must be (a link, a FIFO, a file where a directory
    belongs); the message says which and what to do."""
