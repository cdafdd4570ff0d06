"""The store's exceptions."""

from __future__ import annotations

__all__ = ["StoreError", "DamagedTiles", "IncompleteStore", "DamagedStore"]


class StoreError(RuntimeError):
    """A store that cannot be used (incomplete, foreign key, locked too long)."""


class DamagedTiles(StoreError):
    """Tiles whose stored data no longer match their checksums (their ``done`` marks were cleared)."""

    def __init__(self, path: str, tiles):
        self.tiles = sorted(tiles)
        super().__init__(f"store {path}: {len(self.tiles)} tiles damaged, their done marks were cleared")


class IncompleteStore(RuntimeError):
    """The store asked for does not exist or is not complete."""


class DamagedStore(IncompleteStore):
    """The store is complete but its data no longer match its checksums, or it has another schema."""
