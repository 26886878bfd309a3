# Multiple Objects: "all the X" with one or two instances present, on two hidden surfaces; a forall goal.
templates:
  - family: all_to_surface
    dataset: multiple_objects
    type: move_all
    description: Every instance of a category goes to one surface.
    placeholders:
      object: {type: pickable_object}
      target: {type: surface}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first_source, second_source], [first_source, target], [second_source, target]]
    starts:
      - {object: object, at: first_source, count: [1, 1]}
      - {object: object, at: second_source, count: [0, 1]}
    goal: "(forall (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Put all the {object:plural} on the {target}."
      - "Bring every {object} in the house to the {target}."
      - "Collect all the {object:plural} and place them on the {target}."
      - "Find each {object} and move it to the {target}."
      - "All of the {object:plural} should be on the {target}."
      - "Gather every {object} you can find, and set them all on the {target}."
      - "Move all the {object:plural} over to the {target}."
      - "Could you take all the {object:plural} to the {target}?"

  - family: all_into_container
    dataset: multiple_objects
    type: move_all
    description: Every instance of a category goes inside one container.
    placeholders:
      object: {type: pickable_object}
      container: {type: container}
      first_source: {type: surface, hidden: true}
      second_source: {type: surface, hidden: true}
    distinct: [[first_source, second_source]]
    starts:
      - {object: object, at: first_source, count: [1, 1]}
      - {object: object, at: second_source, count: [0, 1]}
    goal: "(forall (?x - {object}) (inside ?x {container}))"
    phrasings:
      - "Put all the {object:plural} in the {container}."
      - "Store every {object} in the {container}."
      - "Find all the {object:plural} and put them away in the {container}."
      - "Each {object} belongs in the {container}; put them all there."
      - "All of the {object:plural} should be inside the {container}."
      - "Pack every {object} in the house into the {container}."
      - "Could you put all the {object:plural} into the {container}?"
      - "Collect the {object:plural}, all of them, and place them in the {container}."
