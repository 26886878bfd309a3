"""The evaluation harness: every kind of player (built-in, sandboxed, learned, language model) through one loop,
recorded as trajectories with failure labels, scored per split and aggregate."""
