"""Shared I/O for every stage: atomic writes, hashing, output locks, the episode format and its reader."""
