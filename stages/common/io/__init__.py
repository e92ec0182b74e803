"""Storage and data I/O shared by the stages: atomic writes, locks, hashing, the episode reader/writer."""
