"""Benchmarks, run by ``make bench``: each stage's speed side by side with a named peer, as ratios.

Each ``bench/bench_<name>.py`` exposes ``run() -> list[Row]``; ``python -m bench [name ...]`` runs them all
(or the named ones) in one process, prints one table and writes ``out/bench/bench.json``.
"""
