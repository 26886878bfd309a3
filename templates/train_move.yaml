# Single-object rearrangement with the source receptacle named.
templates:
  - family: move_named_source
    dataset: train
    type: move_from_to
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

  - family: move_hidden_source
    dataset: train
    type: move_to
    description: Move one object to a surface; the agent must find where it is.
    placeholders:
      object: {type: pickable_object}
      target: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Put {object:a} on the {target}."
      - "Find {object:a} and put it on the {target}."
      - "Bring {object:a} to the {target}."
      - "Place the {object} on the {target}."
      - "Take the {object} to the {target}."
      - "Look for {object:a} and carry it to the {target}."
      - "I'd like the {object} on the {target}."
      - "Could you put the {object} on the {target}?"
      - "Get {object:a} and leave it on the {target}."
      - "Set {object:a} down on the {target}."
      - "Please move the {object} to the {target}."
      - "Go find the {object}, then put it on the {target}."

  - family: move_into_container
    dataset: train
    type: move_to
    description: Put one object inside a container, which starts closed.
    placeholders:
      object: {type: pickable_object}
      container: {type: container}
      source: {type: surface, hidden: true}
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (inside ?x {container}))"
    phrasings:
      - "Put {object:a} in the {container}."
      - "Store the {object} in the {container}."
      - "Place {object:a} inside the {container}."
      - "Find the {object} and put it away in the {container}."
      - "Pack {object:a} into the {container}."
      - "The {object} belongs in the {container}; put it there."
      - "Open the {container} and put the {object} inside."
      - "Could you keep the {object} in the {container}?"
      - "Bring {object:a} to the {container} and put it in."
      - "Tuck the {object} away inside the {container}."
      - "Get the {object} into the {container}."

  - family: move_out_of_container
    dataset: train
    type: move_from_to
    description: An object starts inside a closed container; take it out onto a surface.
    placeholders:
      object: {type: pickable_object}
      container: {type: container}
      target: {type: surface}
    starts:
      - {object: object, at: container}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Take the {object} out of the {container} and put it on the {target}."
      - "There is {object:a} in the {container}; move it to the {target}."
      - "Get {object:a} from the {container} and place it on the {target}."
      - "Remove the {object} from the {container} and set it on the {target}."
      - "Open the {container}, take out the {object} and leave it on the {target}."
      - "Fetch the {object} from inside the {container} and bring it to the {target}."
      - "Move the {object} from the {container} to the {target}."
      - "Pull {object:a} out of the {container} and carry it to the {target}."
      - "I left {object:a} in the {container}; put it on the {target}, please."
      - "Unpack the {object} from the {container} onto the {target}."
      - "The {object} in the {container} should go on the {target}."
