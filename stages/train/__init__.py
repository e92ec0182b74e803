"""Deep maximum causal entropy IRL per curriculum tier: ``miracle train DATASET --out RUN``."""
