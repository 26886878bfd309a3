# Single-object rearrangement with the source receptacle named.
templates:
  - family: move_named_source
    dataset: train
    description: Move one object from a named surface to another surface.
    placeholders:
      object: {type: pickable_object}
      source: {type: surface}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Move {object:a} from the {source} to the {target}."
      - "Take {object:a} off the {source} and put it on the {target}."
      - "Carry {object:a} from the {source} over to the {target}."
      - "Bring {object:a} from the {source} to the {target}."
      - "Pick up {object:a} from the {source} and set it down on the {target}."
      - "There is {object:a} on the {source}; move it to the {target}."
      - "Get {object:a} from the {source} and leave it on the {target}."
      - "Relocate {object:a} from the {source} to the {target}."
      - "Grab {object:a} on the {source} and place it on the {target}."
      - "Fetch {object:a} from the {source} and drop it off at the {target}."
      - "Transfer {object:a} from the {source} onto the {target}."
