"""Robustness and security suite (issue 6): faults, hostile input, untrusted artifacts, personal data."""
