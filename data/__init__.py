"""Record types, the SQLite study store and its exports."""
