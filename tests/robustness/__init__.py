"""Robustness and security suite (issue 6): faults, hostile input, untrusted artifacts, personal data.

- ``test_kill_resume``: SIGKILL ``miracle ingest`` (and ``--add``) at random file-system events
  (``killpoint``) and random times; reruns byte-identical, no temporaries; a kill while creating the key.
- ``test_write_faults``: ENOSPC at a random write, EROFS from a random call on (monkeypatched: tests run
  as root, and ``chmod`` does not stop root).
- ``test_concurrent_runs``: a second run on a locked output is refused; the lock dies with its process.
- ``test_resume_after_kill``: ``miracle train`` and ``miracle validate-go1`` killed mid-run resume.
- ``test_hostile_input``: hypothesis mutations (``mutate``) of the real DeFINE sample and a simulated
  session, the path attacks one by one, and known hostile cases as regressions.
- ``test_untrusted_artifacts``: no unpickling anywhere, tampered policy artifacts, damaged episodes in
  datasets and re-hashed bundles, deep JSON at every boundary, giant files.
- ``test_personal_data`` (``markers``, ``leaks``), ``test_key_handling``, ``test_kanonymity``.

Figures (kills survived, mutations tried, markers planted, leaks found, ...) are written per test to
``out/robustness/figures.json`` (``figures``) by ``pytest tests/robustness -n 2``; ``make soak`` adds the
long soak's entries (``pytest -m soak -p no:xdist``). Soak tests are deselected when no ``-m`` is given.
"""
