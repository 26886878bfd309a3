"""The household domain, defined once: the facts of a state, the predicates and their kinds, the skills.

facts.py reads states; predicates.py is the predicate table; scene.py names a scene's entities and
what its start must hold; disturbance.py says which objects an agent moved that the goal does not name; table.py is the skill table, each skill written once as data; skills.py reads it as the reference `apply_skill`, the ground operators and the fixed action space. Every layer that means "what a skill does" imports it.
"""

from langbench.domain.disturbance import disturbed_objects, goal_objects
from langbench.domain.facts import HAND_EMPTY, START, fact_text, held_object, robot_location, text_fact
from langbench.domain.predicates import LOCATION, PREDICATES, argument_kinds
from langbench.domain.scene import ObjectRequest, SceneSymbols
from langbench.domain.skills import (
    STOP, GroundSkill, LiftedSkill, accessible_objects, action_space_names, apply_skill, attempt_skill, entities, ground_skills, lifted_skills,
    parse_skill,
)
from langbench.domain.table import BUDGET, DOMAIN, Condition, Domain, Failure, KindRules, Skill

__all__ = [
    "BUDGET", "DOMAIN", "Condition", "Domain", "Failure", "GroundSkill", "KindRules", "LiftedSkill", "Skill", "attempt_skill", "entities",
    "ground_skills", "lifted_skills",
    "HAND_EMPTY", "LOCATION", "ObjectRequest", "PREDICATES", "START", "STOP", "SceneSymbols", "accessible_objects",
    "action_space_names", "apply_skill", "argument_kinds", "disturbed_objects", "fact_text", "goal_objects", "held_object", "parse_skill",
    "robot_location", "text_fact",
]
