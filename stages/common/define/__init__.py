"""DeFINE's on-disk conventions shared by the stages that write DeFINE sessions (simulate, collect).

``format``: the number formatters and UXF's MiniJSON (writer and reader); ``scoring``: the end-of-trial
distance, score, duration and path length in DeFINE's float precision; ``files``: the text of the
movement and ``trial_results.csv`` files; ``names``: the scenario label. Pure functions, no I/O.
"""
