# Two objects: to one or two surfaces, sources named or hidden, and swaps.
templates:
  - family: two_to_one_hidden
    dataset: train
    type: move_two
    description: Move two objects of different categories to the same surface; sources are hidden.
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
      - "Put {first:a} and {second:a} on the {target}."
      - "Bring the {first} and the {second} to the {target}."
      - "Move {first:a} and {second:a} to the {target}."
      - "Find the {first} and the {second} and place both on the {target}."
      - "Take the {first} to the {target}, and the {second} as well."
      - "Set the {first} and the {second} down on the {target}."
      - "Both the {first} and the {second} should end up on the {target}."
      - "Get {first:a} and {second:a} and leave them on the {target}."
      - "Could you put the {first} and the {second} on the {target}?"
      - "Carry the {first} to the {target}, and do the same with the {second}."
      - "I want the {first} and the {second} together on the {target}."

  - family: two_to_one_named
    dataset: train
    type: move_two
    description: Move two objects from one named surface to another.
    placeholders:
      first: {type: pickable_object}
      second: {type: pickable_object}
      source: {type: surface}
      target: {type: surface}
    distinct: [[first, second], [source, target]]
    starts:
      - {object: first, at: source}
      - {object: second, at: source}
    goal: "(and (exists (?x - {first}) (on_top ?x {target})) (exists (?y - {second}) (on_top ?y {target})))"
    phrasings:
      - "Move {first:a} and {second:a} from the {source} to the {target}."
      - "Take the {first} and the {second} off the {source} and put them on the {target}."
      - "Carry the {first} and the {second} from the {source} over to the {target}."
      - "Bring {first:a} and {second:a} from the {source} to the {target}."
      - "The {first} and the {second} on the {source} should go to the {target}."
      - "Pick up the {first} and the {second} from the {source} and set them on the {target}."
      - "Transfer the {first} and the {second} from the {source} onto the {target}."
      - "Clear the {first} and the {second} off the {source}; they belong on the {target}."
      - "Collect the {first} and the {second} from the {source} and put both on the {target}."
      - "There are {first:a} and {second:a} on the {source}; move them to the {target}."
      - "Relocate the {first} and the {second} from the {source} to the {target}."

  - family: two_to_two_hidden
    dataset: train
    type: move_two
    description: Move two objects to two different surfaces; sources are hidden.
    placeholders:
      first: {type: pickable_object}
      first_target: {type: surface}
      second: {type: pickable_object}
      second_target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first, second], [first_target, second_target], [first_source, first_target], [second_source, second_target]]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
    goal: "(and (exists (?x - {first}) (on_top ?x {first_target})) (exists (?y - {second}) (on_top ?y {second_target})))"
    phrasings:
      - "Put {first:a} on the {first_target} and {second:a} on the {second_target}."
      - "Move the {first} to the {first_target} and the {second} to the {second_target}."
      - "Bring the {first} to the {first_target}, and bring the {second} to the {second_target}."
      - "Place {first:a} on the {first_target}, and place {second:a} on the {second_target}."
      - "The {first} goes on the {first_target} and the {second} goes on the {second_target}."
      - "Find the {first} and take it to the {first_target}; also take the {second} to the {second_target}."
      - "Set the {first} down on the {first_target} and the {second} on the {second_target}."
      - "Could you put the {first} on the {first_target} and the {second} on the {second_target}?"
      - "Carry {first:a} to the {first_target} and {second:a} to the {second_target}."
      - "In any order, move the {first} to the {first_target} and the {second} to the {second_target}."
      - "Get the {first} onto the {first_target} and the {second} onto the {second_target}."

  - family: two_to_two_named_source
    dataset: train
    type: move_two
    description: Two objects start on one named surface and go to two different surfaces.
    placeholders:
      first: {type: pickable_object}
      second: {type: pickable_object}
      source: {type: surface}
      first_target: {type: surface}
      second_target: {type: surface}
    distinct: [[first, second], [first_target, second_target], [source, first_target], [source, second_target]]
    starts:
      - {object: first, at: source}
      - {object: second, at: source}
    goal: "(and (exists (?x - {first}) (on_top ?x {first_target})) (exists (?y - {second}) (on_top ?y {second_target})))"
    phrasings:
      - "From the {source}, take the {first} to the {first_target} and the {second} to the {second_target}."
      - "Move the {first} from the {source} to the {first_target} and the {second} from the {source} to the {second_target}."
      - "Take {first:a} and {second:a} off the {source}; put the {first} on the {first_target} and the {second} on the {second_target}."
      - "The {first} and the {second} are on the {source}. Put the {first} on the {first_target} and the {second} on the {second_target}."
      - "Clear the {first} and the {second} off the {source}: the {first} to the {first_target}, the {second} to the {second_target}."
      - "Pick up the {first} from the {source} and put it on the {first_target}, and carry the {second} from the {source} to the {second_target}."
      - "Bring the {first} on the {source} to the {first_target}, and the {second} on the {source} to the {second_target}."
      - "Carry {first:a} from the {source} to the {first_target} and {second:a} from the {source} to the {second_target}."
      - "Both the {first} and the {second} lie on the {source}; the {first} belongs on the {first_target} and the {second} on the {second_target}."
      - "Transfer the {first} from the {source} onto the {first_target} and the {second} from the {source} onto the {second_target}."
      - "Sort out the {source}: the {first} goes to the {first_target} and the {second} goes to the {second_target}."

  - family: swap_objects
    dataset: train
    type: swap
    description: Two objects on two surfaces change places.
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
      - "Swap the {first} on the {first_place} with the {second} on the {second_place}."
      - "The {first} is on the {first_place} and the {second} is on the {second_place}; swap them."
      - "Exchange the places of the {first} on the {first_place} and the {second} on the {second_place}."
      - "Move the {first} from the {first_place} to the {second_place} and the {second} from the {second_place} to the {first_place}."
      - "Switch the {first} on the {first_place} and the {second} on the {second_place}."
      - "Put the {first} from the {first_place} on the {second_place}, and the {second} from the {second_place} on the {first_place}."
      - "Trade the spots of the {first} on the {first_place} and the {second} on the {second_place}."
      - "Let the {first} on the {first_place} and the {second} on the {second_place} change places."
      - "Carry the {first} from the {first_place} to the {second_place}, and bring the {second} back from the {second_place} to the {first_place}."
      - "Have the {first} on the {first_place} and the {second} on the {second_place} swap positions."
      - "Give the {first} on the {first_place} the spot of the {second} on the {second_place}, and the other way round."
