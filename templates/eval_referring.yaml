# Referring Expressions: single-object rearrangements whose object is named only by its appearance,
# never by where it lies: the source is hidden, so the description alone picks the object out.
# Look-alikes (every other category the description fits) are kept out of the scene.
templates:
  - family: refer_move_hidden_source
    dataset: referring_expressions
    type: move_to
    description: Move an object described by appearance to a surface; its source is hidden.
    placeholders:
      object: {type: pickable_object, refer: appearance}
      target: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Put the {object} on the {target}."
      - "Find {object:a} and bring it to the {target}."
      - "Move the {object} to the {target}."
      - "Somewhere in the house is {object:a}; place it on the {target}."
      - "Could you take the {object} to the {target}?"
      - "Look for the {object} and set it down on the {target}."
      - "I want the {object} on the {target}."
      - "Carry the {object} over to the {target}."
      - "Fetch the {object} and leave it on the {target}."
      - "The {object} belongs on the {target}."
      - "Locate {object:a} and put it on the {target}."
      - "Get the {object} and place it on the {target}."
      - "Please set the {object} on the {target}."
      - "Take {object:a} over to the {target}."
      - "Search the house for the {object}, then put it on the {target}."
      - "The {target} needs the {object}; bring it there."
