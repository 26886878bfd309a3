# Referring Expressions: single-object rearrangements whose object is named only by its appearance;
# look-alikes are kept out of the scene.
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

  - family: refer_move_named_source
    dataset: referring_expressions
    type: move_from_to
    description: Move an object described by appearance from a named surface to another.
    placeholders:
      object: {type: pickable_object, refer: appearance}
      source: {type: surface}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Move the {object} over from the {source} to the {target}."
      - "There is {object:a} on the {source}; put it on the {target}."
      - "Take the {object} off the {source} and place it on the {target}."
      - "Bring the {object} that is on the {source} to the {target}."
      - "Pick up the {object} on the {source} and leave it on the {target}."
      - "The {object} on the {source} belongs on the {target}."
      - "Carry {object:a} from the {source} to the {target}."
      - "Get the {object} from the {source} and set it on the {target}."

