"""Compile a grounded goal and a scene into a STRIPS task, search it with pyperplan, keep plan and subgoals."""
