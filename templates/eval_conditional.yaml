# Conditional Instructions: what to do depends on whether a container is open (it is in half the
# episodes); the object of the branch not taken must stay where it started, and every phrasing says
# so (tests/templates/test_library.py ties each phrasing to its goal).
# Each family comes twice, once starting open and once shut (`<<:` repeats the entry), so that the
# split's mix, which gives every family exactly its share, makes the container open in exactly half
# of each family's episodes: an agent that ignores the condition and always does the branch named
# first (or second) is right in half of them, never more (issue 34; a fair coin per episode let one
# side win 56% of 200).
templates:
  - &conditional_open
    family: conditional_open_starts_open
    dataset: conditional_instructions
    type: conditional
    description: If the container is open move the first object, otherwise the second; the other stays put. It starts open.
    placeholders:
      container: {type: container}
      first: {type: pickable_object}
      first_target: {type: surface}
      second: {type: pickable_object}
      second_target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first, second], [first_source, first_target], [second_source, second_target]]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
    start_open: {container: 1.0}
    keep_as_found: [container]
    goal: >-
      (or (and (opened {container}) (exists (?x - {first}) (on_top ?x {first_target})) (forall (?y - {second}) (on_top ?y {second_source})))
          (and (closed {container}) (exists (?y - {second}) (on_top ?y {second_target})) (forall (?x - {first}) (on_top ?x {first_source}))))
    phrasings:
      - "If the {container} is open, put {first:a} on the {first_target}; otherwise put {second:a} on the {second_target}. Leave the other alone."
      - "Check the {container}. If it is open, move the {first} to the {first_target}; if closed, the {second} to the {second_target}. Move only one."
      - "When the {container} is open, bring the {first} to the {first_target}; if not, the {second} to the {second_target}. Leave the other alone."
      - "Take the {first} to the {first_target} if the {container} is open, else the {second} to the {second_target}. Move only one."
      - "Is the {container} open? Then place the {first} on the {first_target}. If not, place the {second} on the {second_target}. The other stays put."
      - "In case the {container} is open, carry {first:a} to the {first_target}; otherwise carry {second:a} to the {second_target}, nothing more."
      - "Should the {container} be open, the {first} goes on the {first_target}; if it is shut, the {second} goes on the {second_target}. The other stays where it is."
      - "If the {container} is open, the {first} belongs on the {first_target}; if it is closed, the {second} belongs on the {second_target}. Move just that one."

  - <<: *conditional_open
    family: conditional_open_starts_shut
    description: If the container is open move the first object, otherwise the second; the other stays put. It starts shut.
    start_open: {container: 0.0}

  - &conditional_closed
    family: conditional_closed_starts_open
    dataset: conditional_instructions
    type: conditional
    description: If the container is closed move the first object, otherwise the second; the other stays put. It starts open.
    placeholders:
      container: {type: container}
      first: {type: pickable_object}
      first_target: {type: surface}
      second: {type: pickable_object}
      second_target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first, second], [first_source, first_target], [second_source, second_target]]
    starts:
      - {object: first, at: first_source}
      - {object: second, at: second_source}
    start_open: {container: 1.0}
    keep_as_found: [container]
    goal: >-
      (or (and (closed {container}) (exists (?x - {first}) (on_top ?x {first_target})) (forall (?y - {second}) (on_top ?y {second_source})))
          (and (opened {container}) (exists (?y - {second}) (on_top ?y {second_target})) (forall (?x - {first}) (on_top ?x {first_source}))))
    phrasings:
      - "If the {container} is closed, put {first:a} on the {first_target}; otherwise put {second:a} on the {second_target}. Leave the other alone."
      - "Should the {container} be shut, move the {first} to the {first_target}; if it is open, the {second} to the {second_target}. Move only one."
      - "When the {container} is closed, bring the {first} to the {first_target}; if it is open, the {second} to the {second_target}. Leave the other alone."
      - "Take the {first} to the {first_target} if the {container} is closed, or the {second} to the {second_target} if it is open. Move only one."
      - "Is the {container} closed? Then set the {first} on the {first_target}. If not, set the {second} on the {second_target}. The other stays put."
      - "Provided the {container} is closed, carry {first:a} to the {first_target}; otherwise carry {second:a} to the {second_target}, nothing more."
      - "Check whether the {container} is closed: if so, the {first} goes on the {first_target}; if not, the {second} goes on the {second_target}. The other stays where it is."
      - "If the {container} is closed, the {first} belongs on the {first_target}; if it is open, the {second} belongs on the {second_target}. Move just that one."

  - <<: *conditional_closed
    family: conditional_closed_starts_shut
    description: If the container is closed move the first object, otherwise the second; the other stays put. It starts shut.
    start_open: {container: 0.0}
