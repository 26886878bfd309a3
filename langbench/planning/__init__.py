"""Compile a grounded goal into clauses over the scene, search the agent's skills optimally, keep plan and subgoals.

The skills themselves live in langbench/domain; task.py grounds the goal to normal form and
builds the instance-level STRIPS task (the pyperplan reference and what pddl/ mirrors);
clauses.py and search.py are the fast path solve.py takes (tested against domain.apply_skill).
"""
