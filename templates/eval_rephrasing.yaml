# Instruction Rephrasing: train goals in words never used in training (nouns reordered, other verbs).
templates:
  - family: rephrase_move_named_source
    dataset: rephrasing
    description: The goal of move_named_source, said differently.
    placeholders:
      object: {type: pickable_object}
      source: {type: surface}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "To the {target}, bring {object:a} that is on the {source}."
      - "Shift {object:a} off the {source} onto the {target}."
      - "The {target} needs the {object} that is sitting on the {source}."
      - "Haul the {object} over from the {source} to the {target}."
      - "From the {source}, deliver {object:a} to the {target}."
      - "Onto the {target} with the {object} from the {source}, please."
      - "Lift the {object} from the {source} and lay it on the {target}."
      - "Convey {object:a} from the {source} across to the {target}."

  - family: rephrase_move_hidden_source
    dataset: rephrasing
    description: The goal of move_hidden_source, said differently.
    placeholders:
      object: {type: pickable_object}
      target: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "On the {target}, lay down {object:a}."
      - "Deliver the {object} to the {target}."
      - "The {target} is where the {object} should be; see to it."
      - "Track down {object:a} and deposit it on the {target}."
      - "Drop {object:a} off on the {target}."
      - "Rest the {object} on the {target}."
      - "Hunt for the {object}, then position it on the {target}."
      - "Onto the {target}, transport the {object} from wherever it lies."

  - family: rephrase_two_to_one_hidden
    dataset: rephrasing
    description: The goal of two_to_one_hidden, nouns in the other order and other verbs.
    placeholders:
      first: {type: pickable_object}
      second: {type: pickable_object}
      target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first, second], [first_source, target], [second_source, target]]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
    goal: "(and (exists (?x - {first}) (on_top ?x {target})) (exists (?y - {second}) (on_top ?y {target})))"
    phrasings:
      - "Deliver the {second} and the {first} to the {target}."
      - "Onto the {target} go {second:a} and {first:a}."
      - "The {target} should hold the {second} as well as the {first}."
      - "Gather the {second} and the {first} on the {target}."
      - "Collect {first:a} and {second:a}, and deposit them on the {target}."
      - "Lay both the {second} and the {first} on the {target}."
      - "Assemble the {first} and the {second} on the {target}."
      - "To the {target}, haul the {second} and the {first}."

  - family: rephrase_swap_objects
    dataset: rephrasing
    description: The goal of swap_objects, said differently.
    placeholders:
      first: {type: pickable_object}
      first_place: {type: surface}
      second: {type: pickable_object}
      second_place: {type: surface}
    distinct: [[first, second], [first_place, second_place]]
    starts:
      - {object: first, at: first_place}
      - {object: second, at: second_place}
    goal: "(and (exists (?x - {first}) (on_top ?x {second_place})) (exists (?y - {second}) (on_top ?y {first_place})))"
    phrasings:
      - "Interchange the {second} on the {second_place} and the {first} on the {first_place}."
      - "On the {second_place} lies the {second}, on the {first_place} the {first}: swap the two."
      - "Flip the positions of the {second} on the {second_place} and the {first} on the {first_place}."
      - "Relocate the {second} from the {second_place} to the {first_place}, and the {first} from the {first_place} to the {second_place}."
      - "Rearrange things so the {first} from the {first_place} is on the {second_place} and the {second} from the {second_place} is on the {first_place}."
      - "Transpose the {second} on the {second_place} and the {first} on the {first_place}."
      - "Reverse the spots of the {first} on the {first_place} and the {second} on the {second_place}."
      - "Shuffle the {second} from the {second_place} over to the {first_place} and the {first} from the {first_place} over to the {second_place}."
