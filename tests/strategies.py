"""Hypothesis strategies shared by the logic, planning and PDDL tests: goal trees over given leaves."""

from __future__ import annotations

from hypothesis import strategies as st

from langbench.logic import And, Exists, Expr, ForAll, Not, Or


def goal_trees(atoms: st.SearchStrategy[Expr], max_leaves: int, variables: st.SearchStrategy[str] | None = None,
               exists_types: st.SearchStrategy[str] | None = None,
               forall_types: st.SearchStrategy[str] | None = None) -> st.SearchStrategy[Expr]:
    """and / or / not over `atoms`, plus exists / forall over `variables` when quantifier types are given."""
    def branches(inner: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
        options = [
            st.builds(lambda c: And(tuple(c)), st.lists(inner, min_size=1, max_size=3)),
            st.builds(lambda c: Or(tuple(c)), st.lists(inner, min_size=1, max_size=3)),
            st.builds(Not, inner),
        ]
        if variables is not None and exists_types is not None and forall_types is not None:
            options += [st.builds(Exists, variables, exists_types, inner), st.builds(ForAll, variables, forall_types, inner)]
        return st.one_of(*options)

    return st.recursive(atoms, branches, max_leaves=max_leaves)
