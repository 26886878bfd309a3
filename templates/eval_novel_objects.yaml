# Novel Objects: single-object moves of the held-out categories (`heldout: true` admits no other).
templates:
  - family: novel_move_hidden_source
    dataset: novel_objects
    description: Move one object to a surface; the source is hidden.
    placeholders:
      object: {type: pickable_object, heldout: true}
      target: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Put the {object} on the {target}, please."
      - "Find {object:a} and move it to the {target}."
      - "Could you bring {object:a} to the {target}?"
      - "Look around for the {object} and put it on the {target}."
      - "Carry the {object} to the {target}."
      - "Place {object:a} on top of the {target}."
      - "Get the {object} and set it down on the {target}."
      - "I would like {object:a} on the {target}."

  - family: novel_move_named_source
    dataset: novel_objects
    description: Move one object from a named surface to another.
    placeholders:
      object: {type: pickable_object, heldout: true}
      source: {type: surface}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Move the {object} from the {source} to the {target}, please."
      - "Take {object:a} from the {source} and put it on the {target}."
      - "The {object} on the {source} should go to the {target}."
      - "Could you carry the {object} from the {source} to the {target}?"
      - "Pick the {object} up off the {source} and place it on the {target}."
      - "Bring the {object} over from the {source} to the {target}."
      - "There is {object:a} on the {source}; set it on the {target}."
      - "Get the {object} off the {source} and onto the {target}."
