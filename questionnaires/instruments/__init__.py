"""The instrument data files (``<id>-<version>.toml``); a package so that wheels ship them as package data."""
