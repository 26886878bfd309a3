"""Compile a grounded goal into clauses over the scene, search the agent's skills optimally, keep plan and subgoals.

The skills themselves are the skill table of langbench/domain; task.py grounds the goal to normal
form and builds the instance-level STRIPS task from the table (the pyperplan reference, and the
search for any table but the standard one); clauses.py and search.py are the fast path solve.py
takes for the standard table (tested against domain.attempt_skill).
"""
