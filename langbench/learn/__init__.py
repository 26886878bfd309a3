"""Learned baselines: behaviour cloning, DAgger and PPO on the train split, and the agent that plays them.

This package reads episodes and the environment (it sits beside evaluate in the data flow); nothing
below it imports it. It needs the `learn` extra (PyTorch, stable-baselines3, sb3-contrib, transformers).
The policy reads what any agent reads (instruction, symbolic view, feedback) through
`langbench.env.wrappers`; only the trainers' experts see the stored plans or plan from the true state.
"""
