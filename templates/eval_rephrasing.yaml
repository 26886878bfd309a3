# Instruction Rephrasing: train goals in words never used in training (nouns reordered, other verbs);
# every train task type has a family here, so the split can follow train's mix.
templates:
  - family: rephrase_move_named_source
    dataset: rephrasing
    type: move_from_to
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
    type: move_to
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
    type: move_two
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
    type: swap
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

  - family: rephrase_clear_from_surface
    dataset: rephrasing
    type: move_off
    description: The goal of clear_from_surface, said differently.
    placeholders:
      object: {type: pickable_object}
      surface: {type: surface}
    starts:
      - {object: object, at: surface}
    goal: "(and (hand_empty) (not (exists (?x - {object}) (on_top ?x {surface}))))"
    phrasings:
      - "From the {surface}, shift the {object} away."
      - "The {surface} should end up without the {object} on it."
      - "Lift away the {object} that rests on the {surface}."
      - "Off the {surface} with the {object}, please."
      - "Relieve the {surface} of the {object}."
      - "Haul the {object} away from the {surface}."
      - "Rid the {surface} of the {object}."
      - "On the {surface} sits the {object}; clear it away."

  - family: rephrase_close_container
    dataset: rephrasing
    type: close
    description: The goal of close_container, said differently.
    placeholders:
      container: {type: container}
    start_open: {container: 1.0}
    goal: "(closed {container})"
    phrasings:
      - "Shut the door of the {container}, please."
      - "The {container} was left ajar; seal it."
      - "Swing the {container} closed."
      - "See to it that the {container} is shut."
      - "Ease the {container} closed."
      - "The {container} is standing open. Fix that."
      - "Seal up the {container}."
      - "Nudge the {container} shut."

  - family: rephrase_open_container
    dataset: rephrasing
    type: open
    description: The goal of open_container, said differently.
    placeholders:
      container: {type: container}
    goal: "(opened {container})"
    phrasings:
      - "Unseal the {container}."
      - "Crack the {container} open."
      - "The {container} needs to be opened."
      - "Throw the {container} open."
      - "Ease the {container} open."
      - "See to it that the {container} is open."
      - "Pry the {container} open, please."
      - "Have the {container} standing open."

  - family: rephrase_go_to_receptacle
    dataset: rephrasing
    type: go_to
    description: The goal of go_to_receptacle, said differently.
    placeholders:
      receptacle: {type: receptacle}
    goal: "(robot_at {receptacle})"
    phrasings:
      - "Travel to the {receptacle}."
      - "Proceed to the {receptacle}."
      - "The {receptacle} is where you should be."
      - "Position yourself at the {receptacle}."
      - "Approach the {receptacle}."
      - "Over to the {receptacle}, please."
      - "Find your way to the {receptacle}."
      - "Park yourself beside the {receptacle}."

  - family: rephrase_find_and_hold
    dataset: rephrasing
    type: find
    description: The goal of find_and_hold, said differently.
    placeholders:
      object: {type: pickable_object}
      source: {type: receptacle, hidden: true}
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (holding ?x))"
    phrasings:
      - "Track down {object:a} and keep hold of it."
      - "Seize the {object}."
      - "Hunt for {object:a} and clutch it."
      - "Take hold of the {object}."
      - "Keep {object:a} in your gripper."
      - "Lift {object:a} and keep it."
      - "Scout out the {object}, then grasp it."
      - "Have the {object} in your hand."
