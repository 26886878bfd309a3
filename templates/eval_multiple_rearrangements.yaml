# Multiple Rearrangements: three objects (training has at most two).
templates:
  - family: three_to_one
    dataset: multiple_rearrangements
    type: move_three
    description: Move three objects of different categories to one surface; sources are hidden.
    placeholders:
      first: {type: pickable_object}
      second: {type: pickable_object}
      third: {type: pickable_object}
      target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
      third_source: {type: surface, hidden: true}
    distinct: [[first, second], [first, third], [second, third], [first_source, target], [second_source, target], [third_source, target]]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
      - {object: third, at: third_source}
    goal: "(and (exists (?x - {first}) (on_top ?x {target})) (exists (?y - {second}) (on_top ?y {target})) (exists (?z - {third}) (on_top ?z {target})))"
    phrasings:
      - "Put {first:a}, {second:a} and {third:a} on the {target}."
      - "Bring the {first}, the {second} and the {third} to the {target}."
      - "Move {first:a}, {second:a} and {third:a} over to the {target}."
      - "Find the {first}, the {second} and the {third}, and place all three on the {target}."
      - "The {target} should end up with the {first}, the {second} and the {third} on it."
      - "Carry the {first}, the {second} and the {third} to the {target}, in any order."
      - "Could you set the {first}, the {second} and the {third} down on the {target}?"
      - "Gather {first:a}, {second:a} and {third:a} together on the {target}."

  - family: three_to_three
    dataset: multiple_rearrangements
    type: move_three
    description: Move three objects to three different surfaces; sources are hidden.
    placeholders:
      first: {type: pickable_object}
      first_target: {type: surface}
      second: {type: pickable_object}
      second_target: {type: surface}
      third: {type: pickable_object}
      third_target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
      third_source: {type: surface, hidden: true}
    distinct:
      - [first, second]
      - [first, third]
      - [second, third]
      - [first_target, second_target]
      - [first_target, third_target]
      - [second_target, third_target]
      - [first_source, first_target]
      - [second_source, second_target]
      - [third_source, third_target]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
      - {object: third, at: third_source}
    goal: "(and (exists (?x - {first}) (on_top ?x {first_target})) (exists (?y - {second}) (on_top ?y {second_target})) (exists (?z - {third}) (on_top ?z {third_target})))"
    phrasings:
      - "Put {first:a} on the {first_target}, {second:a} on the {second_target} and {third:a} on the {third_target}."
      - "Move the {first} to the {first_target}, the {second} to the {second_target} and the {third} to the {third_target}."
      - "The {first} goes on the {first_target}, the {second} on the {second_target}, and the {third} on the {third_target}."
      - "Bring the {first} to the {first_target}; also bring the {second} to the {second_target} and the {third} to the {third_target}."
      - "Could you place the {first} on the {first_target}, the {second} on the {second_target} and the {third} on the {third_target}?"
      - "Take {first:a} to the {first_target}, {second:a} to the {second_target} and {third:a} to the {third_target}."
      - "I want the {first} on the {first_target}, the {second} on the {second_target} and the {third} on the {third_target}."
      - "Carry the {first} over to the {first_target}, the {second} over to the {second_target} and the {third} over to the {third_target}."
