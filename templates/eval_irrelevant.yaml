# Irrelevant Instruction Text: a true sentence about another object in the scene comes with the task.
templates:
  - family: distractor_move_hidden_source
    dataset: irrelevant_text
    type: move_to
    description: Move an object to a surface; a sentence names another object where it really lies.
    placeholders:
      object: {type: pickable_object}
      target: {type: surface}
      distractor: {type: pickable_object}
      distractor_place: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[object, distractor], [source, target]]
    starts:
      - {object: object, at: source}
      - {object: distractor, at: distractor_place}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "There is {distractor:a} on the {distractor_place}. Put {object:a} on the {target}."
      - "I can see {distractor:a} on the {distractor_place}, but what I need is for the {object} to be on the {target}."
      - "Put the {object} on the {target}. The {distractor} on the {distractor_place} can stay where it is."
      - "Someone left {distractor:a} on the {distractor_place}. Anyway, please bring the {object} to the {target}."
      - "The {distractor} is on the {distractor_place}, which is fine. Move {object:a} to the {target}."
      - "Never mind the {distractor} on the {distractor_place}; take the {object} to the {target}."
      - "You will notice {distractor:a} on the {distractor_place}; it has nothing to do with this. Place the {object} on the {target}."
      - "Bring {object:a} to the {target}. By the way, there is {distractor:a} on the {distractor_place}."

  - family: distractor_move_named_source
    dataset: irrelevant_text
    type: move_from_to
    description: Move an object between named surfaces; a sentence names another object where it really lies.
    placeholders:
      object: {type: pickable_object}
      source: {type: surface}
      target: {type: surface}
      distractor: {type: pickable_object}
      distractor_place: {type: surface}
    distinct: [[object, distractor], [source, target]]
    starts:
      - {object: object, at: source}
      - {object: distractor, at: distractor_place}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Move the {object} from the {source} to the {target}. There is also {distractor:a} on the {distractor_place}."
      - "No need to bother with the {distractor} on the {distractor_place}; just carry the {object} from the {source} to the {target}."
      - "{distractor:a} is lying on the {distractor_place}. Take the {object} off the {source} and put it on the {target}."
      - "Bring {object:a} from the {source} to the {target}; the {distractor} on the {distractor_place} is not needed."
      - "I put {distractor:a} on the {distractor_place} earlier. Now please move the {object} from the {source} to the {target}."
      - "Ignore the {distractor} on the {distractor_place} and get the {object} from the {source} onto the {target}."
      - "Pick up the {object} on the {source} and set it on the {target}. The {distractor} on the {distractor_place} is not part of this."
      - "While the {distractor} sits on the {distractor_place}, move {object:a} from the {source} to the {target}."
