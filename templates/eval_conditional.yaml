# Conditional Instructions: what to do depends on whether a container is open (it is in half the
# episodes); the object of the branch not taken must stay where it started.
templates:
  - family: conditional_open
    dataset: conditional_instructions
    type: conditional
    description: If the container is open move the first object, otherwise the second; the other stays put.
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
    start_open: {container: 0.5}
    keep_as_found: [container]
    goal: >-
      (or (and (opened {container}) (exists (?x - {first}) (on_top ?x {first_target})) (forall (?y - {second}) (on_top ?y {second_source})))
          (and (closed {container}) (exists (?y - {second}) (on_top ?y {second_target})) (forall (?x - {first}) (on_top ?x {first_source}))))
    phrasings:
      - "If the {container} is open, put {first:a} on the {first_target} and leave the {second} where it is; otherwise, put {second:a} on the {second_target} and leave the {first} alone."
      - "Check the {container}: if it is open, move the {first} to the {first_target} without touching the {second}, and if it is closed, move the {second} to the {second_target} without touching the {first}."
      - "When the {container} is open, bring the {first} to the {first_target} and let the {second} stay put. If not, bring the {second} to the {second_target} instead and let the {first} stay put."
      - "Take the {first} to the {first_target} if the {container} is open, keeping the {second} where it is; if the {container} is closed, take the {second} to the {second_target}, keeping the {first} where it is."
      - "Is the {container} open? Then place the {first} on the {first_target} and do not move the {second}. Otherwise place the {second} on the {second_target} and do not move the {first}."
      - "In case the {container} is open, carry {first:a} to the {first_target} but leave the {second} where it was; in any other case, carry {second:a} to the {second_target} and leave the {first} untouched."
      - "Should the {container} be open, the {first} goes on the {first_target} while the {second} stays where it is; if it is shut, the {second} goes on the {second_target} while the {first} stays where it is."
      - "Look at the {container}: if it is open, the {first} should go to the {first_target} and the {second} must not move; if it is closed, the {second} should go to the {second_target} and the {first} must not move."

  - family: conditional_closed
    dataset: conditional_instructions
    type: conditional
    description: If the container is closed move the first object, otherwise the second; the other stays put.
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
    start_open: {container: 0.5}
    keep_as_found: [container]
    goal: >-
      (or (and (closed {container}) (exists (?x - {first}) (on_top ?x {first_target})) (forall (?y - {second}) (on_top ?y {second_source})))
          (and (opened {container}) (exists (?y - {second}) (on_top ?y {second_target})) (forall (?x - {first}) (on_top ?x {first_source}))))
    phrasings:
      - "If the {container} is closed, put {first:a} on the {first_target} and leave the {second} where it is; otherwise, put {second:a} on the {second_target} and leave the {first} alone."
      - "Should the {container} be shut, move the {first} to the {first_target} and keep your hands off the {second}; if it is open, move the {second} to the {second_target} and keep your hands off the {first}."
      - "When the {container} is closed, bring the {first} to the {first_target} and let the {second} stay put. If it is open, bring the {second} to the {second_target} instead and let the {first} stay put."
      - "Take the {first} to the {first_target} if the {container} is closed, or the {second} to the {second_target} if the {container} is open; whichever you do, do not move the other one."
      - "Is the {container} closed? Then set the {first} on the {first_target} and leave the {second} alone. If not, set the {second} on the {second_target} and leave the {first} alone."
      - "Provided the {container} is closed, carry {first:a} to the {first_target} but leave the {second} where it was; otherwise carry {second:a} to the {second_target} and leave the {first} untouched."
      - "First check whether the {container} is closed: if so, the {first} belongs on the {first_target} and the {second} stays where it is, and if not, the {second} belongs on the {second_target} and the {first} stays where it is."
      - "The {first} goes to the {first_target} if the {container} is closed, and the {second} goes to the {second_target} if it is open; the object you do not move must stay where it is."
