"""Executors that run a stage's items on local worker processes or on Ray."""
